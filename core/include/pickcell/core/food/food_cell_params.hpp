#pragma once
// A food recipe's own section (`food` in the JSON): the product model, the
// three-finger gripper and the product's mechanics, the natural spread, the
// rejection limits, and how the cell runs (command level, handling, grasp,
// belt and robot speed).

#include <string_view>

#include "pickcell/core/food/command_link.hpp"
#include "pickcell/core/food/food_product.hpp"
#include "pickcell/core/food/grasp_deformation.hpp"
#include "pickcell/core/food/pick_pipeline.hpp"

namespace pickcell::food {

/// The grasp vector fixed off-line (the paper), or searched about it on the
/// measured contour for the smallest imbalance (its future work:
/// adaptive_grasp.hpp).
enum class GraspMode { kFixed, kAdaptive };

std::string_view to_string(GraspMode mode);
/// "fixed" or "adaptive"; throws InvalidInput naming them.
GraspMode grasp_mode_from_string(std::string_view text);

struct FoodCellParams {
  FoodProduct product = FoodProduct::kBurger;
  ThreeFingerGripper gripper;  ///< r0, Δr01, Δr02, μ, the drive
  ProductMechanics mechanics;  ///< stiffness, vulnerability
  double risk_limit = 1.0;     ///< grasps whose risk index is above are not executed
  double size_sd = 0.02;       ///< the products' spread per axis (relative)
  double edge_roughness_m = 0.0008;
  /// A product whose measured length or width is off its model's by more than
  /// this share is rejected before the grasp (the paper: 7%); 0 rejects none.
  double reject_size_deviation = 0.07;
  CommandLevel level = CommandLevel::kOperational;
  Handling handling = Handling::kOneByOne;
  GraspMode grasp = GraspMode::kFixed;
  double belt_speed_m_per_s = 0.10;
  double supply_per_min = 50.0;  ///< products the belt brings
  double speed_fraction = 1.0;   ///< of the robot's rated speed
};

/// The recipe defaults for a product: its gripper ring set to its standard
/// grasp's reach, its own mechanics.
FoodCellParams standard_food_params(FoodProduct product);

/// Throws InvalidInput whose field() is the JSON pointer of the first bad value.
void validate(const FoodCellParams& params);

}  // namespace pickcell::food

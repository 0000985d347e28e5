#pragma once
// The paper's Figs. 15 and 16: the grasp imbalance of a product as one of its
// dimensions moves off the standard size, under the standard (off-line) grasp
// vector applied to the inertia vector measured on each varied outline.

#include <string_view>
#include <vector>

#include "pickcell/core/food/grasp_deformation.hpp"

namespace pickcell::food {

/// A product dimension to vary.
enum class FoodDimension { kLength, kWidth, kNarrow };

/// The burger's "major" and "minor" axes, the trapezoid's "h", "b" and "b1",
/// the fillet's and the breast's "length" and "width". Throws InvalidInput
/// naming the product's accepted names.
FoodDimension food_dimension_from_name(FoodProduct product, std::string_view name);

/// One point of a curve.
struct DeformationPoint {
  double deviation = 0.0;  ///< the dimension's relative change (0.07 = 7% larger)
  /// The imbalance force in the product's measured frame: x along V_I, y across.
  Vec2 force_product_n = Vec2::Zero();
  GraspDeformation grasp;
};

/// `steps` points from `from` to `to` (relative deviations, -0.5 .. 0.5,
/// steps 2 .. 1001), the gripper and the product's mechanics at their
/// standard settings. Throws InvalidInput for a range out of bounds.
std::vector<DeformationPoint> deformation_curve(FoodProduct product, FoodDimension dimension,
                                                double from, double to, int steps);

}  // namespace pickcell::food

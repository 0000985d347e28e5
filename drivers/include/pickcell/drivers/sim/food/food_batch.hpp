#pragma once
// The food paper's calibration batches, on the simulated cell: products of a
// recipe arrive on the belt at random positions and orientations; the camera
// site measures each (its inertia vector, its length and width against the
// model's); products off size beyond the recipe's limit, grasps planned on
// what the camera measured that are infeasible (a fingertip off the grasp
// ring, a contact outside its friction cone, a finger touching nothing), and
// grasps whose risk index is above its limit, are rejected and counted
// apart, each kind on its own; the rest
// queue for the robot (pick_pipeline), which misses those it cannot reach
// in time; each one picked is grasped with the fixed grasp vector (eq. 1) at
// its predicted position (or the adaptive grasp searched about it on the
// measured outline, for a recipe that asks for it), and its outcome is the transition's
// (grasp_transition): the presence sensor's signal after the lift.

#include <cmath>
#include <cstdint>
#include <map>
#include <string>
#include <string_view>
#include <vector>

#include "pickcell/core/food/food_cell_params.hpp"
#include "pickcell/drivers/sim/food/food_item.hpp"
#include "pickcell/drivers/sim/food/grasp_transition.hpp"

namespace pickcell::sim::food {

using pickcell::food::FoodCellParams;

/// The cell's error budget on where things are (1 sd each, except the
/// encoder's count, which is a quantum). Each term is what a plant's own part
/// gives, not a share fitted to a failure rate:
/// - the vision: the centroid and axis that product_finder measures on the
///   sim's own 1.5 px/mm frames are within 0.04 mm and 0.05° of the truth
///   (measured over 100 burgers under either lighting); the camera-to-belt
///   transform adds its fit's residual, about 0.1 mm over the belt plane;
/// - the belt: the travel between the capture and the pick is a difference
///   of two encoder counts, each latched to within half a count (the PCB
///   cell's 2000-pulse encoder on a 50 mm roller: 0.079 mm a count), the
///   camera's trigger latching the capture count within ~1 ms (0.1 mm at the
///   belt's 0.1 m/s), and an uncalibrated share of the travel (the belt's
///   stretch under a varying load: 0.01%). A relative error per trial, as
///   before (0.05% of 0.5-1 m: 0.3-0.6 mm), is a scale error, which the
///   belt's calibration takes out, not a trial-to-trial scatter;
/// - the Adept One's repeatability, ±0.025 mm.
struct FoodPlacementErrors {
  double centroid_sd_m = 0.0001;
  double axis_sd_rad = 0.1 * M_PI / 180.0;
  double belt_travel_sd = 0.0001;  ///< relative to the travel
  double repeatability_sd_m = 0.000025;
  double belt_count_m = M_PI * 0.05 / 2000.0;  ///< one encoder count of travel
  double capture_latch_sd_s = 0.001;           ///< the capture's count latched late or early
};

struct FoodBatchOptions {
  int trials = 500;  ///< products arriving
  std::uint64_t seed = 1;
  /// Each dimension's mean offset from the model, as FoodSpread::offset
  /// (the paper's burgers with a short axis 7% off: {0, 0.07, 0}).
  pickcell::food::FoodDims size_offset{0.0, 0.0, 0.0};
  FoodPlacementErrors errors;
};

/// What became of one product that arrived. A product is checked at the
/// camera site in this order: its size, then the planned grasp's
/// feasibility, then its risk; the first that fails is its fate.
enum class FoodFate { kPicked, kRejectedSize, kRejectedInfeasible, kRejectedRisk, kMissed };

std::string_view to_string(FoodFate fate);

/// One product's way through the cell, for the trial record and the console.
struct FoodTrial {
  int index = 0;  ///< in arrival order
  /// The product as the camera captured it (`at_m`, `angle_rad` on the belt
  /// plane at the capture).
  FoodItem item;
  double capture_t_s = 0.0;
  pickcell::food::PlanarVector inertia_measured;  ///< V_I^C as the camera measured it
  pickcell::food::PlanarVector grasp_planned;     ///< V_g^C at the capture (eq. 1)
  double size_deviation = 0.0;                    ///< measured at the camera
  /// The adaptive grasp's correction of the fixed vector's (zero for a fixed
  /// recipe): its centre's offset on the belt plane and its turn.
  Vec2 adaptive_offset_m = Vec2::Zero();
  double adaptive_turn_rad = 0.0;
  /// Why the planned grasp is infeasible (rejected_infeasible only), in words.
  std::string infeasible;
  FoodFate fate = FoodFate::kPicked;
  // Picked only:
  double pick_t_s = 0.0;                        ///< when the fingers closed
  pickcell::food::PlanarVector grasp_executed;  ///< where the robot closed them
  double span_m = 0.0;                          ///< pick to place
  TransitionResult transition;                  ///< strike, transition, lift
  bool presence() const { return fate == FoodFate::kPicked && transition.presence(); }
};

struct FoodBatchResult {
  int trials = 0;
  int held = 0;                         ///< picked, and the presence sensor saw it after the lift
  int failed = 0;                       ///< picked, and the sensor saw nothing
  std::map<std::string, int> failures;  ///< by the transition's end
  int rejected_size = 0;
  int rejected_infeasible = 0;  ///< the planned grasp off the ring or out of a cone
  int rejected_risk = 0;
  int missed = 0;
  double products_per_min = 0.0;
  double comms_share = 0.0;  ///< link time over cycle time
  double mean_span_m = 0.0;
  double mean_imbalance_n = 0.0;  ///< |F| of the grasps made
  int picked() const { return held + failed; }
  int rejected() const { return rejected_size + rejected_infeasible + rejected_risk; }
  double failure_rate() const { return picked() > 0 ? double(failed) / picked() : 0.0; }
};

struct FoodBatchRun {
  FoodBatchResult summary;
  std::vector<FoodTrial> trials;  ///< one per product, in arrival order
};

/// Runs one seeded batch. Throws InvalidInput for bad parameters. A recipe
/// with the adaptive grasp plans each product's grasp by adaptive_grasp on
/// the outline the camera measured, and executes it at the predicted pose.
FoodBatchResult run_food_batch(const FoodCellParams& params, const FoodBatchOptions& options);

/// The same batch, with every product's record.
FoodBatchRun run_food_batch_trials(const FoodCellParams& params, const FoodBatchOptions& options);

/// The largest relative deviation of the product's length and width from its
/// model's, measured along and across its inertia vector.
double size_deviation(const Polygon2& outline_m, pickcell::food::FoodProduct product);

}  // namespace pickcell::sim::food

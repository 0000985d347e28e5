#include "pickcell/drivers/sim/food/food_batch.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <random>

#include "pickcell/core/errors.hpp"
#include "pickcell/core/food/adaptive_grasp.hpp"
#include "pickcell/core/food/belt_calibration.hpp"
#include "pickcell/core/food/product_finder.hpp"

namespace pickcell::sim::food {
namespace {

using namespace pickcell::food;

// Where products lie in the camera's view when captured.
constexpr double kViewHalfLength_m = 0.05;
constexpr double kViewHalfWidth_m = 0.12;

/// Extent of an outline along and across a direction.
std::pair<double, double> extents(const Polygon2& outline, const PlanarVector& axis) {
  const Vec2 u = axis.direction(), v(-u.y(), u.x());
  double lo_u = 1e9, hi_u = -1e9, lo_v = 1e9, hi_v = -1e9;
  for (const Vec2& p : outline) {
    const Vec2 d = p - axis.origin;
    lo_u = std::min(lo_u, d.dot(u)), hi_u = std::max(hi_u, d.dot(u));
    lo_v = std::min(lo_v, d.dot(v)), hi_v = std::max(hi_v, d.dot(v));
  }
  return {hi_u - lo_u, hi_v - lo_v};
}

PlanarVector moved(const PlanarVector& v, const Vec2& by) { return {v.origin + by, v.angle_rad}; }

}  // namespace

double size_deviation(const Polygon2& outline, FoodProduct product) {
  const PlanarVector axis = inertia_vector(outline);
  const auto [length, width] = extents(outline, axis);
  const FoodDims d = standard_dims(product);
  return std::max(std::abs(length / d.length_m - 1.0), std::abs(width / d.width_m - 1.0));
}

std::string_view to_string(FoodFate fate) {
  switch (fate) {
    case FoodFate::kPicked:
      return "picked";
    case FoodFate::kRejectedSize:
      return "rejected_size";
    case FoodFate::kRejectedInfeasible:
      return "rejected_infeasible";
    case FoodFate::kRejectedRisk:
      return "rejected_risk";
    case FoodFate::kMissed:
      return "missed";
  }
  return "unknown";
}

FoodBatchResult run_food_batch(const FoodCellParams& params, const FoodBatchOptions& options) {
  return run_food_batch_trials(params, options).summary;
}

FoodBatchRun run_food_batch_trials(const FoodCellParams& params, const FoodBatchOptions& options) {
  validate(params);
  if (options.trials < 1 || options.trials > 1000000)
    throw InvalidInput("trials must be 1 to 1000000", "/trials");
  std::mt19937_64 rng(options.seed);
  std::normal_distribution<double> unit(0.0, 1.0);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  FoodSpread spread;
  spread.size_sd = params.size_sd;
  spread.edge_roughness_m = params.edge_roughness_m;
  spread.offset = options.size_offset;
  const ProductGrasp grasp = standard_grasp(params.product);

  const FoodPlacementErrors& e = options.errors;
  FoodBatchRun run_out;
  FoodBatchResult& out = run_out.summary;
  out.trials = options.trials;
  std::vector<FoodTrial>& arrivals = run_out.trials;
  std::vector<TrackedProduct> tracked;
  std::vector<std::size_t> tracked_arrival;
  arrivals.reserve(options.trials);
  double t_s = 0.0;
  const double gap_s = 60.0 / params.supply_per_min;
  for (int i = 0; i < options.trials; ++i) {
    FoodTrial a;
    a.index = i;
    a.item = make_food_item(params.product, spread, rng);
    // Products come at random spacing, position and orientation.
    t_s += gap_s * (0.5 + uniform(rng));
    a.item.at_m = {kViewHalfLength_m * (2.0 * uniform(rng) - 1.0),
                   kViewHalfWidth_m * (2.0 * uniform(rng) - 1.0)};
    a.item.angle_rad = 2.0 * M_PI * uniform(rng);
    a.capture_t_s = t_s;
    // The camera site: the inertia vector as measured, and the size check.
    const Polygon2 seen = belt_outline(a.item);
    // What the camera measured: the outline as it is, shifted by the
    // centroid's error and turned by the axis's about its centre, so that its
    // inertia vector is the measured V_I^C.
    const PlanarVector truth = inertia_vector(seen);
    const Vec2 centroid_error = e.centroid_sd_m * Vec2(unit(rng), unit(rng));
    const double axis_error = e.axis_sd_rad * unit(rng);
    const Eigen::Rotation2Dd turn(axis_error);
    Polygon2 measured;
    measured.reserve(seen.size());
    for (const Vec2& p : seen)
      measured.push_back(truth.origin + centroid_error + turn * (p - truth.origin));
    PlanarVector inertia = truth;
    inertia.origin += centroid_error;
    inertia.angle_rad = wrap_angle(inertia.angle_rad + axis_error);
    a.inertia_measured = inertia;
    a.grasp_planned = online_grasp(inertia, grasp, 1.0);
    a.size_deviation = size_deviation(measured, params.product);
    if (params.reject_size_deviation > 0.0 && a.size_deviation > params.reject_size_deviation) {
      a.fate = FoodFate::kRejectedSize;
      ++out.rejected_size;
    } else {
      // The grasp simulated on what the camera saw, before it is executed;
      // the adaptive grasp searched about the fixed vector's there.
      GraspDeformation planned;
      if (params.grasp == GraspMode::kAdaptive) {
        const AdaptiveGrasp adaptive = adaptive_grasp(measured, a.grasp_planned, params.gripper,
                                                      params.mechanics, AdaptiveSearch{});
        a.adaptive_offset_m = adaptive.offset_m;
        a.adaptive_turn_rad = adaptive.turn_rad;
        a.grasp_planned = adaptive.grasp;
        planned = adaptive.deformation;
      } else {
        planned = simulate_grasp(measured, a.grasp_planned, params.gripper, params.mechanics);
      }
      // An infeasible grasp is not executed (the issue, §3): the planner
      // holds it to its ring and friction cones on what the camera saw.
      if (!planned.feasible) {
        a.fate = FoodFate::kRejectedInfeasible;
        a.infeasible = planned.infeasible;
        ++out.rejected_infeasible;
      } else if (planned.risk_index > params.risk_limit) {
        a.fate = FoodFate::kRejectedRisk;
        ++out.rejected_risk;
      }
    }
    if (a.fate == FoodFate::kPicked) {
      tracked.push_back({t_s, a.item.at_m});
      tracked_arrival.push_back(arrivals.size());
    }
    arrivals.push_back(std::move(a));
  }

  PipelineSettings pipeline;
  pipeline.handling = params.handling;
  pipeline.level = params.level;
  pipeline.speed_fraction = params.speed_fraction;
  pipeline.belt.belt_speed_m_per_s = params.belt_speed_m_per_s;
  const PipelineResult run = run_pipeline(tracked, pipeline);
  out.products_per_min = run.picked_per_min();
  out.comms_share = run.link_share();

  const Vec2 along(1.0, 0.0);
  double span_sum = 0.0, imbalance_sum = 0.0;
  for (std::size_t k = 0; k < tracked.size(); ++k) {
    const ScheduledPick& pick = run.picks[k];
    FoodTrial& a = arrivals[tracked_arrival[k]];
    if (pick.missed) {
      a.fate = FoodFate::kMissed;
      ++out.missed;
      continue;
    }
    // Where the product really is when the fingers close, and where the
    // robot put them: the predicted travel, the encoder's error, the arm's.
    const double travel = pick.pick_m.x() - tracked[k].at_capture_m.x();
    FoodItem at_pick = a.item;
    // The travel the encoder gives: two latched counts (each within half a
    // count), the capture latched a little late or early, and the belt's
    // uncalibrated stretch.
    const double count_error_m = e.belt_count_m * ((uniform(rng) - 0.5) - (uniform(rng) - 0.5));
    const double latch_error_m = params.belt_speed_m_per_s * e.capture_latch_sd_s * unit(rng);
    at_pick.at_m = predict_on_belt(
        a.item.at_m, along,
        travel * (1.0 + e.belt_travel_sd * unit(rng)) + count_error_m + latch_error_m);
    const PlanarVector executed = moved(
        a.grasp_planned, Vec2(travel, 0.0) + e.repeatability_sd_m * Vec2(unit(rng), unit(rng)));
    a.pick_t_s = pick.pick_s;
    a.grasp_executed = executed;
    a.span_m = pick.span_m;
    const Polygon2 outline = belt_outline(at_pick);
    TransitionBody body;
    body.mass_kg = at_pick.mass_kg;
    body.belt_friction = at_pick.belt_friction;
    GraspDeformation contact = simulate_grasp(outline, executed, params.gripper, params.mechanics);
    for (int f = 0; f < 3; ++f)
      body.contact_friction[f] =
          params.gripper.friction * at_pick.friction_factor_at(contact.fingers[f].point);
    // The transition starts from this same grasp (simulated once, not twice).
    a.transition = simulate_transition(outline, executed, params.gripper, params.mechanics, body,
                                       std::move(contact));
    const TransitionResult& r = a.transition;
    span_sum += pick.span_m;
    imbalance_sum += r.grasp.force_n.norm();
    if (r.presence()) {
      ++out.held;
    } else {
      ++out.failed;
      ++out.failures[std::string(to_string(r.end))];
    }
  }
  if (out.picked() > 0) {
    out.mean_span_m = span_sum / out.picked();
    out.mean_imbalance_n = imbalance_sum / out.picked();
  }
  return run_out;
}

}  // namespace pickcell::sim::food

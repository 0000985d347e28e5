#include "pickcell/core/planner.hpp"

#include <cmath>
#include <optional>
#include <string>

#include "pickcell/core/flat_grasp.hpp"
#include "pickcell/core/rolling_lift.hpp"
#include "plan_timer.hpp"

namespace pickcell {

GraspPlan plan_grasp(const Points& points, const Recipe& recipe, const EdgeModel& edge_model) {
  detail::LapTimer timer;
  // A capture is 12 bytes a point; copying it would be that much new memory
  // (page faults included) on every plan. Only a cloud with NaN/inf is copied.
  const std::size_t nonfinite = count_nonfinite(points);
  std::optional<Points> finite_points;
  if (nonfinite > 0) {
    finite_points = points;
    sanitize_cloud(*finite_points);
  } else {
    check_cloud(points);
  }
  const Points& cloud = finite_points ? *finite_points : points;
  const double sanitize_ms = timer.lap_ms();
  GraspPlan plan = recipe.strategy == Strategy::kFlat
                       ? plan_flat_grasp(cloud, recipe)
                       : plan_rolling_lift(cloud, recipe, edge_model);
  if (nonfinite > 0) {
    plan.warnings.insert(
        plan.warnings.begin(),
        std::to_string(nonfinite) + " points with NaN or infinite coordinates were dropped");
  }
  plan.timing.sanitize_ms = sanitize_ms;
  plan.timing.total_ms = timer.total_ms();
  return plan;
}

void warm_up_planners() {
  // An elliptical 500 x 250 mm piece, gently domed, on a 5 mm grid: big enough
  // for the rolling lift to find an outline and place its cups.
  Points points;
  for (double x = -0.25; x <= 0.25; x += 0.005) {
    for (double y = -0.125; y <= 0.125; y += 0.005) {
      const double r = std::pow(x / 0.25, 2) + std::pow(y / 0.125, 2);
      if (r <= 1.0) {
        points.emplace_back(static_cast<float>(x), static_cast<float>(y),
                            static_cast<float>(0.01 * (1.0 - r)));
      }
    }
  }
  Recipe recipe;
  const RasterEdgeModel edge_model;
  for (const Strategy strategy : {Strategy::kFlat, Strategy::kRolling}) {
    recipe.strategy = strategy;
    plan_grasp(points, recipe, edge_model);
  }
}

}  // namespace pickcell

#include "pickcell/core/planner.hpp"

#include <string>

#include "pickcell/core/flat_grasp.hpp"
#include "pickcell/core/rolling_lift.hpp"

namespace pickcell {

GraspPlan plan_grasp(Points points, const Recipe& recipe, const EdgeModel& edge_model) {
  const CloudReport report = sanitize_cloud(points);
  GraspPlan plan = recipe.strategy == Strategy::kFlat
                       ? plan_flat_grasp(points, recipe)
                       : plan_rolling_lift(points, recipe, edge_model);
  if (report.points_dropped_nonfinite > 0) {
    plan.warnings.insert(plan.warnings.begin(),
                         std::to_string(report.points_dropped_nonfinite) +
                             " points with NaN or infinite coordinates were dropped");
  }
  return plan;
}

}  // namespace pickcell

#pragma once
// One entry point for both strategies: sanitise the cloud, then plan with the
// recipe's strategy.

#include "pickcell/core/edge_model.hpp"
#include "pickcell/core/grasp_plan.hpp"
#include "pickcell/core/point_cloud.hpp"
#include "pickcell/core/recipe.hpp"

namespace pickcell {

/// Sanitises `points` (dropping NaN/inf; throws InvalidInput for too few or a
/// degenerate set) and plans the recipe's strategy. Warnings of the sanitiser
/// (dropped points) are added to the plan.
GraspPlan plan_grasp(Points points, const Recipe& recipe, const EdgeModel& edge_model);

}  // namespace pickcell

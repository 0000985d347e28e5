#pragma once
// The regret score of the rolling lift, equations (1)-(3) of the meat paper:
//
//   R_cups = (1/N) Σ_i c_i,  c_i = (‖s_i − p_ci‖ − margin)²  if rim point s_i is inside the
//                                  meat edge, else the outside penalty (1.0)
//   R_meat = (1/M) Σ_j m_j,  m_j = sqrt(max(0, ‖p_j − s_cj‖ − margin)) for edge point p_j
//                                  outside every cup, else 0
//   R      = R_cups + R_meat⁴
//
// s_i are the 16 rim points of each cup (N = 48), p_j the resampled edge points,
// p_ci the edge point closest to s_i and s_cj the rim point closest to p_j.
// Below the margin the root's argument in R_meat is negative; we clamp it at zero,
// so an edge point within the margin of a cup costs nothing, as one inside does.

#include "pickcell/core/geometry.hpp"
#include "pickcell/core/grasp_plan.hpp"
#include "pickcell/core/gripper.hpp"
#include "pickcell/core/recipe.hpp"

namespace pickcell {

/// Regret of the cup array translated by `offset_pca` in the PCA plane.
Regret compute_regret(const GripperSpec& gripper, const Polygon2& edge, const Vec2& offset_pca,
                      const RollingParams& params);

/// The result of minimising the regret over the array's x-y translation.
struct RegretOptimum {
  Vec2 offset_pca = Vec2::Zero();
  Regret regret;
  int evaluations = 0;
};

/// Coordinate descent over (x, y) from `start_pca`.
///
/// Step schedule and stopping rule: with step h (first optimizer_step_m), each
/// coordinate in turn evaluates +h and −h, takes the lower of the two if it lowers
/// R, and keeps walking that way for as long as R keeps falling. When a sweep over
/// both coordinates improves nothing, h is halved. It stops when h falls below
/// optimizer_tolerance_m, or after kMaxRegretEvaluations evaluations.
RegretOptimum minimize_regret(const GripperSpec& gripper, const Polygon2& edge,
                              const Vec2& start_pca, const RollingParams& params);

/// The rolling lift's placement: coordinate descent from the centroid (the
/// paper's initial placement) and from four starts, one in each quadrant of the
/// room the array has to move in (a quarter of the edge model's free length and
/// width off the centroid); the lowest regret wins.
///
/// Why more than one start: a belly has a near-mirror image of every good
/// placement (either end, either long edge), and R has many shallow local minima
/// along the edge. From the centroid alone the first step decides the basin, so
/// millimetre differences between edge models sent the cups to opposite ends.
/// Comparing the basins makes that a decision on R itself. (A tie rule, taking
/// the +x basin when two are within 3%, was tried and agreed less often.)
RegretOptimum place_cups_by_regret(const GripperSpec& gripper, const Polygon2& edge,
                                   const RollingParams& params);

inline constexpr int kMaxRegretEvaluations = 5000;

}  // namespace pickcell

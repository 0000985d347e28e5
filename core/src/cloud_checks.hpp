#pragma once
// Private helper: sanitize_cloud's checks on moments already taken, for
// plan_grasp, which takes the moments once and hands them on to the planner.

#include "pickcell/core/pca_frame.hpp"
#include "pickcell/core/point_cloud.hpp"

namespace pickcell::detail {

/// Throws InvalidInput, as sanitize_cloud does, for a cloud of `points` finite
/// points with these moments that is too small or degenerate.
void check_cloud_moments(std::size_t points, const CloudMoments& moments,
                         const CloudLimits& limits = {});

/// Whether every sum behind the moments is finite, which holds exactly when
/// every coordinate is: a NaN or an infinity makes its sums NaN or infinite,
/// and float coordinates cannot overflow a double sum of squares.
bool moments_finite(const CloudMoments& moments);

}  // namespace pickcell::detail

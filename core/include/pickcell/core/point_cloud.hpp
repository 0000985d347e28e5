#pragma once
// The segmented point cloud the planners work on: xyz in metres, in the frame the
// camera driver reports (the robot base frame on a calibrated cell).

#include <Eigen/Core>
#include <cstddef>
#include <vector>

namespace pickcell {

/// Packed xyz points in metres. float, as cameras deliver them and PCL stores them.
using Points = std::vector<Eigen::Vector3f>;

/// Limits a cloud must meet before a planner accepts it.
struct CloudLimits {
  std::size_t min_points = 50;
  /// The second principal axis must span at least this much (rejects collinear clouds).
  double min_extent_m = 0.005;
};

/// What sanitising removed or found.
struct CloudReport {
  std::size_t points_in = 0;
  std::size_t points_dropped_nonfinite = 0;
};

/// Drops NaN/inf points in place, then throws InvalidInput if the cloud has fewer
/// than `limits.min_points` valid points or is degenerate: all points in one spot
/// or along one line.
CloudReport sanitize_cloud(Points& points, const CloudLimits& limits = {});

/// The number of points with a NaN or infinite coordinate.
std::size_t count_nonfinite(const Points& points);

/// sanitize_cloud's checks for a cloud without NaN/inf points, which it leaves
/// as it is: throws InvalidInput if it has too few points or is degenerate.
void check_cloud(const Points& points, const CloudLimits& limits = {});

}  // namespace pickcell

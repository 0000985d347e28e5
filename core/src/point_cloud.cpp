#include "pickcell/core/point_cloud.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <string>

#include "pickcell/core/errors.hpp"
#include "pickcell/core/pca_frame.hpp"

namespace pickcell {

CloudReport sanitize_cloud(Points& points, const CloudLimits& limits) {
  CloudReport report;
  report.points_in = points.size();
  const auto finite_end =
      std::remove_if(points.begin(), points.end(), [](const Eigen::Vector3f& p) {
        return !std::isfinite(p.x()) || !std::isfinite(p.y()) || !std::isfinite(p.z());
      });
  report.points_dropped_nonfinite = static_cast<std::size_t>(points.end() - finite_end);
  points.erase(finite_end, points.end());

  if (points.size() < limits.min_points) {
    throw InvalidInput("the cloud has " + std::to_string(points.size()) + " valid points (of " +
                       std::to_string(report.points_in) + "); at least " +
                       std::to_string(limits.min_points) + " are needed");
  }

  // Degeneracy: the spread along the second principal axis tells a line or a
  // single spot apart from a surface patch.
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver(compute_moments(points).covariance,
                                                        Eigen::EigenvaluesOnly);
  const Eigen::Vector3d variances = solver.eigenvalues();  // ascending
  const double largest_sd = std::sqrt(std::max(0.0, variances(2)));
  const double second_sd = std::sqrt(std::max(0.0, variances(1)));
  if (largest_sd < limits.min_extent_m) {
    throw InvalidInput("the cloud is degenerate: all points lie within " +
                       std::to_string(largest_sd * 1000.0) + " mm of one spot");
  }
  if (second_sd < limits.min_extent_m) {
    throw InvalidInput("the cloud is degenerate: the points lie along one line (spread across it " +
                       std::to_string(second_sd * 1000.0) + " mm)");
  }
  return report;
}

}  // namespace pickcell

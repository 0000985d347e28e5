#include "pickcell/core/point_cloud.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <string>

#include "cloud_checks.hpp"
#include "pickcell/core/errors.hpp"
#include "pickcell/core/pca_frame.hpp"

namespace pickcell {

namespace {

bool finite(const Eigen::Vector3f& p) {
  return std::isfinite(p.x()) && std::isfinite(p.y()) && std::isfinite(p.z());
}

void check_count(std::size_t points, std::size_t points_in, const CloudLimits& limits) {
  if (points < limits.min_points) {
    throw InvalidInput("the cloud has " + std::to_string(points) + " valid points (of " +
                       std::to_string(points_in) + "); at least " +
                       std::to_string(limits.min_points) + " are needed");
  }
}

void check_spread(const CloudMoments& moments, const CloudLimits& limits) {
  // Degeneracy: the spread along the second principal axis tells a line or a
  // single spot apart from a surface patch.
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver(moments.covariance, Eigen::EigenvaluesOnly);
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
}

/// The checks after the non-finite points are gone; `points_in` counted them.
void check_finite_cloud(const Points& points, std::size_t points_in, const CloudLimits& limits) {
  check_count(points.size(), points_in, limits);
  check_spread(compute_moments(points), limits);
}

}  // namespace

void detail::check_cloud_moments(std::size_t points, const CloudMoments& moments,
                                 const CloudLimits& limits) {
  check_count(points, points, limits);
  check_spread(moments, limits);
}

bool detail::moments_finite(const CloudMoments& moments) {
  return moments.centroid.allFinite() && moments.covariance.allFinite();
}

CloudReport sanitize_cloud(Points& points, const CloudLimits& limits) {
  CloudReport report;
  report.points_in = points.size();
  const auto finite_end = std::remove_if(points.begin(), points.end(),
                                         [](const Eigen::Vector3f& p) { return !finite(p); });
  report.points_dropped_nonfinite = static_cast<std::size_t>(points.end() - finite_end);
  points.erase(finite_end, points.end());
  check_finite_cloud(points, report.points_in, limits);
  return report;
}

std::size_t count_nonfinite(const Points& points) {
  return static_cast<std::size_t>(std::count_if(
      points.begin(), points.end(), [](const Eigen::Vector3f& p) { return !finite(p); }));
}

void check_cloud(const Points& points, const CloudLimits& limits) {
  if (count_nonfinite(points) > 0) {
    throw InvalidInput("the cloud has points with NaN or infinite coordinates");
  }
  check_finite_cloud(points, points.size(), limits);
}

}  // namespace pickcell

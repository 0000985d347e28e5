#include "pickcell/core/pca_frame.hpp"

#include <Eigen/Eigenvalues>
#include <cmath>

#include "pickcell/core/errors.hpp"

namespace pickcell {

PcaFrame compute_pca_frame(const Points& points, const Vec3& up) {
  if (points.empty()) throw InvalidInput("cannot compute a PCA frame of an empty cloud");

  // Sums are shifted by the first point so that clouds far from the origin keep
  // their precision in the covariance.
  const Vec3 shift = points.front().cast<double>();
  Vec3 sum = Vec3::Zero();
  Eigen::Matrix3d sum_outer = Eigen::Matrix3d::Zero();
  for (const auto& p : points) {
    const Vec3 d = p.cast<double>() - shift;
    sum += d;
    sum_outer.noalias() += d * d.transpose();
  }
  const double n = static_cast<double>(points.size());
  const Vec3 mean_shifted = sum / n;
  const Eigen::Matrix3d cov = sum_outer / n - mean_shifted * mean_shifted.transpose();
  const Vec3 centroid = shift + mean_shifted;

  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver(cov);
  // Eigen returns ascending eigenvalues: column 2 is the largest axis.
  Vec3 x = solver.eigenvectors().col(2);
  Vec3 z = solver.eigenvectors().col(0);
  if (z.dot(up) < 0.0) z = -z;

  // Third central moment along x decides the x sign (see header). The same pass
  // measures the box in the provisional frame (x and y flip together below).
  const Vec3 y_provisional = z.cross(x);
  double third_moment = 0.0;
  Eigen::AlignedBox3d box;
  for (const auto& p : points) {
    const Vec3 d = p.cast<double>() - centroid;
    const double u = d.dot(x);
    third_moment += u * u * u;
    box.extend(Vec3(u, d.dot(y_provisional), d.dot(z)));
  }
  third_moment /= n;
  const double sd_x = std::sqrt(std::max(solver.eigenvalues()(2), 0.0));
  const double skew = sd_x > 0.0 ? third_moment / (sd_x * sd_x * sd_x) : 0.0;
  const bool flip = std::abs(skew) > 1e-3
                        ? skew < 0.0
                        : (x.x() < -1e-9 || (std::abs(x.x()) <= 1e-9 && x.y() < 0.0));
  if (flip) {
    x = -x;
    const Vec3 lo = box.min();
    const Vec3 hi = box.max();
    box = Eigen::AlignedBox3d(Vec3(-hi.x(), -hi.y(), lo.z()), Vec3(-lo.x(), -lo.y(), hi.z()));
  }
  const Vec3 y = z.cross(x);

  PcaFrame frame;
  Eigen::Matrix3d R;
  R.col(0) = x;
  R.col(1) = y;
  R.col(2) = z;
  frame.X_cloud_pca.linear() = R;
  frame.X_cloud_pca.translation() = centroid;
  frame.box_pca = box;
  frame.variances_m2 =
      Vec3(solver.eigenvalues()(2), solver.eigenvalues()(1), solver.eigenvalues()(0));
  return frame;
}

}  // namespace pickcell

namespace pickcell {

Points to_pca_frame(const Points& points_cloud, const PcaFrame& frame) {
  const Eigen::Isometry3f X_pca_cloud = frame.X_cloud_pca.inverse().cast<float>();
  Points out;
  out.reserve(points_cloud.size());
  for (const auto& p : points_cloud) out.push_back(X_pca_cloud * p);
  return out;
}

}  // namespace pickcell

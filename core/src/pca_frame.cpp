#include "pickcell/core/pca_frame.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>

#include "pickcell/core/errors.hpp"
#include "plan_frames.hpp"
#include "vector_dispatch.hpp"

namespace pickcell {
namespace {

static_assert(sizeof(Eigen::Vector3f) == 3 * sizeof(float), "Points are packed xyz triples");

/// Sums of the shifted coordinates and their products: the first PCA pass.
struct Moments {
  Vec3 sum = Vec3::Zero();
  Eigen::Matrix3d sum_outer = Eigen::Matrix3d::Zero();
};

PICKCELL_VECTOR_BODY Moments sum_moments_body(const Points& points, const Vec3& shift) {
  // Double precision, as an Eigen loop had it; scalar accumulators so that the
  // loop vectorises (an Eigen 3x3 accumulator does not).
  const float* xyz = points.front().data();
  const std::size_t n = points.size();
  const double s0 = shift.x(), s1 = shift.y(), s2 = shift.z();
  double sx = 0, sy = 0, sz = 0, sxx = 0, sxy = 0, sxz = 0, syy = 0, syz = 0, szz = 0;
#pragma omp simd reduction(+ : sx, sy, sz, sxx, sxy, sxz, syy, syz, szz)
  for (std::size_t i = 0; i < n; ++i) {
    const double x = xyz[3 * i] - s0;
    const double y = xyz[3 * i + 1] - s1;
    const double z = xyz[3 * i + 2] - s2;
    sx += x;
    sy += y;
    sz += z;
    sxx += x * x;
    sxy += x * y;
    sxz += x * z;
    syy += y * y;
    syz += y * z;
    szz += z * z;
  }
  Moments m;
  m.sum = Vec3(sx, sy, sz);
  m.sum_outer << sxx, sxy, sxz, sxy, syy, syz, sxz, syz, szz;
  return m;
}
PICKCELL_VECTOR_DISPATCH(Moments, sum_moments, (const Points& points, const Vec3& shift),
                         (points, shift))

/// The second pass: third central moment along x and the box in the frame (x, y, z).
struct Spread {
  double third_moment_sum = 0.0;
  Eigen::AlignedBox3d box;
};

PICKCELL_VECTOR_BODY Spread measure_spread_body(const Points& points, const Vec3& centroid,
                                                const Eigen::Matrix3d& axes) {
  const float* xyz = points.front().data();
  const std::size_t n = points.size();
  const double c0 = centroid.x(), c1 = centroid.y(), c2 = centroid.z();
  const double x0 = axes(0, 0), x1 = axes(1, 0), x2 = axes(2, 0);
  const double y0 = axes(0, 1), y1 = axes(1, 1), y2 = axes(2, 1);
  const double z0 = axes(0, 2), z1 = axes(1, 2), z2 = axes(2, 2);
  constexpr double kInf = std::numeric_limits<double>::infinity();
  double m3 = 0.0;
  double u_lo = kInf, v_lo = kInf, w_lo = kInf;
  double u_hi = -kInf, v_hi = -kInf, w_hi = -kInf;
#pragma omp simd reduction(+ : m3) reduction(min : u_lo, v_lo, w_lo) \
    reduction(max : u_hi, v_hi, w_hi)
  for (std::size_t i = 0; i < n; ++i) {
    const double a = xyz[3 * i] - c0;
    const double b = xyz[3 * i + 1] - c1;
    const double c = xyz[3 * i + 2] - c2;
    const double u = a * x0 + b * x1 + c * x2;
    const double v = a * y0 + b * y1 + c * y2;
    const double w = a * z0 + b * z1 + c * z2;
    m3 += u * u * u;
    u_lo = std::min(u_lo, u);
    u_hi = std::max(u_hi, u);
    v_lo = std::min(v_lo, v);
    v_hi = std::max(v_hi, v);
    w_lo = std::min(w_lo, w);
    w_hi = std::max(w_hi, w);
  }
  return {m3, Eigen::AlignedBox3d(Vec3(u_lo, v_lo, w_lo), Vec3(u_hi, v_hi, w_hi))};
}
PICKCELL_VECTOR_DISPATCH(Spread, measure_spread,
                         (const Points& points, const Vec3& centroid, const Eigen::Matrix3d& axes),
                         (points, centroid, axes))

}  // namespace

CloudMoments compute_moments(const Points& points) {
  if (points.empty()) throw InvalidInput("cannot compute the moments of an empty cloud");
  // Sums are shifted by the first point so that clouds far from the origin keep
  // their precision in the covariance.
  const Vec3 shift = points.front().cast<double>();
  const Moments moments = sum_moments(points, shift);
  const double n = static_cast<double>(points.size());
  const Vec3 mean_shifted = moments.sum / n;
  return {shift + mean_shifted, moments.sum_outer / n - mean_shifted * mean_shifted.transpose()};
}

PcaFrame compute_pca_frame(const Points& points, const Vec3& up) {
  if (points.empty()) throw InvalidInput("cannot compute a PCA frame of an empty cloud");
  return detail::compute_pca_frame(points, compute_moments(points), up);
}

PcaFrame detail::compute_pca_frame(const Points& points, const CloudMoments& moments,
                                   const Vec3& up) {
  if (points.empty()) throw InvalidInput("cannot compute a PCA frame of an empty cloud");
  const Vec3& centroid = moments.centroid;
  const double n = static_cast<double>(points.size());

  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver(moments.covariance);
  // Eigen returns ascending eigenvalues: column 2 is the largest axis.
  Vec3 x = solver.eigenvectors().col(2);
  Vec3 z = solver.eigenvectors().col(0);
  if (z.dot(up) < 0.0) z = -z;

  // Third central moment along x decides the x sign (see header). The same pass
  // measures the box in the provisional frame (x and y flip together below).
  const Vec3 y_provisional = z.cross(x);
  Eigen::Matrix3d provisional;
  provisional << x, y_provisional, z;
  const Spread spread = measure_spread(points, centroid, provisional);
  const double third_moment = spread.third_moment_sum / n;
  Eigen::AlignedBox3d box = spread.box;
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

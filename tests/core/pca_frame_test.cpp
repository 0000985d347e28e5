#include "pickcell/core/pca_frame.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "test_clouds.hpp"

namespace pickcell {
namespace {

double angle_deg(const Vec3& a, const Vec3& b) {
  return std::acos(std::clamp(a.normalized().dot(b.normalized()), -1.0, 1.0)) * 180.0 / M_PI;
}

Pose tilt_pose() {
  Pose X = Pose::Identity();
  X.linear() = (Eigen::AngleAxisd(0.7, Vec3::UnitZ()) * Eigen::AngleAxisd(0.35, Vec3::UnitX()) *
                Eigen::AngleAxisd(-0.2, Vec3::UnitY()))
                   .toRotationMatrix();
  X.translation() = Vec3(0.4, -0.3, 1.2);
  return X;
}

TEST(PcaFrame, TiltedRectangleNormalWithinHalfDegree) {
  // A 500 × 250 mm rectangle with 1 mm of deterministic height noise, then tilted.
  const Points flat = test::grid_cloud(
      0.25, 0.125, 0.004, [](double x, double y) { return 0.001 * std::sin(97.0 * x + 31.0 * y); });
  const Pose X = tilt_pose();
  const PcaFrame frame = compute_pca_frame(test::transformed(flat, X));
  const Vec3 true_normal = X.rotation().col(2);
  EXPECT_LT(angle_deg(frame.X_cloud_pca.rotation().col(2), true_normal), 0.5);
  EXPECT_GT(frame.X_cloud_pca.rotation().col(2).z(), 0.0);  // towards the camera (+z)
  // x along the long side (either sign), and a right-handed frame.
  EXPECT_LT(std::min(angle_deg(frame.X_cloud_pca.rotation().col(0), X.rotation().col(0)),
                     angle_deg(-frame.X_cloud_pca.rotation().col(0), X.rotation().col(0))),
            0.5);
  EXPECT_NEAR(frame.X_cloud_pca.rotation().determinant(), 1.0, 1e-9);
  EXPECT_TRUE(frame.X_cloud_pca.translation().isApprox(X.translation(), 1e-3));
}

TEST(PcaFrame, ShuffledPointsGiveTheSameFrame) {
  // An asymmetric piece (a wedge of thickness) and a symmetric one (sign fallback).
  const Points wedge = test::transformed(
      test::grid_cloud(0.25, 0.12, 0.005,
                       [](double x, double) { return 0.02 * (x + 0.25) * (x + 0.25); }),
      tilt_pose());
  const Points symmetric = test::grid_cloud(0.25, 0.12, 0.005, [](double, double) { return 0.0; });
  for (const Points* cloud : {&wedge, &symmetric}) {
    const PcaFrame a = compute_pca_frame(*cloud);
    for (unsigned seed : {1u, 2u, 3u}) {
      const PcaFrame b = compute_pca_frame(test::shuffled(*cloud, seed));
      EXPECT_TRUE(a.X_cloud_pca.rotation().isApprox(b.X_cloud_pca.rotation(), 1e-6));
      EXPECT_TRUE(a.X_cloud_pca.translation().isApprox(b.X_cloud_pca.translation(), 1e-6));
    }
  }
}

TEST(PcaFrame, FollowsTheCloudWhenItMoves) {
  // A trapezoid, wider at +x: its skew along x fixes the sign of x. (A symmetric
  // cloud cannot have an equivariant sign; it falls back to the cloud's +x.)
  Points wedge;
  for (const auto& p : test::grid_cloud(
           0.25, 0.12, 0.005, [](double x, double y) { return 0.03 * x * x + 0.01 * y; })) {
    if (std::abs(p.y()) < 0.03 + 0.18 * (p.x() + 0.25)) wedge.push_back(p);
  }
  const PcaFrame a = compute_pca_frame(wedge);
  Pose X = Pose::Identity();
  X.linear() = Eigen::AngleAxisd(2.5, Vec3::UnitZ()).toRotationMatrix();
  X.translation() = Vec3(1.0, 2.0, 0.5);
  const PcaFrame b = compute_pca_frame(test::transformed(wedge, X));
  EXPECT_TRUE((X * a.X_cloud_pca).isApprox(b.X_cloud_pca, 1e-5));
}

}  // namespace
}  // namespace pickcell

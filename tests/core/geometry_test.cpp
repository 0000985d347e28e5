#include "pickcell/core/geometry.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace pickcell {
namespace {

Polygon2 square(double half) {
  return {{-half, -half}, {half, -half}, {half, half}, {-half, half}};
}

TEST(Geometry, AreaSignFollowsOrientation) {
  Polygon2 ccw = square(0.5);
  EXPECT_DOUBLE_EQ(signed_area(ccw), 1.0);
  std::reverse(ccw.begin(), ccw.end());
  EXPECT_DOUBLE_EQ(signed_area(ccw), -1.0);
}

TEST(Geometry, ContainsInsideAndOutside) {
  const Polygon2 l = {{0, 0}, {2, 0}, {2, 1}, {1, 1}, {1, 2}, {0, 2}};
  EXPECT_TRUE(contains(l, Vec2(0.5, 0.5)));
  EXPECT_TRUE(contains(l, Vec2(0.5, 1.5)));
  EXPECT_FALSE(contains(l, Vec2(1.5, 1.5)));  // the notch
  EXPECT_FALSE(contains(l, Vec2(3.0, 0.5)));
}

TEST(Geometry, ResampleKeepsSpacingAndPerimeter) {
  const Polygon2 sq = square(0.5);  // perimeter 4 m
  const Polygon2 r = resample(sq, 0.01);
  ASSERT_EQ(r.size(), 400u);
  for (std::size_t i = 0; i < r.size(); ++i) {
    EXPECT_NEAR((r[(i + 1) % r.size()] - r[i]).norm(), 0.01, 1e-9);
  }
  EXPECT_NEAR(perimeter(r), 4.0, 1e-9);
}

TEST(Geometry, IouOfShiftedSquares) {
  const Polygon2 a = square(0.5);
  Polygon2 b = a;
  for (Vec2& p : b) p.x() += 0.5;  // overlap 0.5 of 1.5
  EXPECT_NEAR(polygon_iou(a, a), 1.0, 1e-9);
  EXPECT_NEAR(polygon_iou(a, b, 0.005), 0.5 / 1.5, 0.01);
}

TEST(Geometry, LocalFrameMoves) {
  Pose X = Pose::Identity();
  X.translation() = Vec3(1, 2, 3);
  const Pose up = translated_along_local_z(X * Eigen::AngleAxisd(M_PI / 2, Vec3::UnitX()), 1.0);
  EXPECT_TRUE(up.translation().isApprox(Vec3(1, 1, 3), 1e-12));  // local z is world -y
  const Pose tilted = rotated_about_local_y(X, 0.3);
  EXPECT_TRUE(tilted.translation().isApprox(X.translation()));
  EXPECT_NEAR(std::acos(tilted.rotation().col(2).dot(Vec3::UnitZ())), 0.3, 1e-12);
}

}  // namespace
}  // namespace pickcell

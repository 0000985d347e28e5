#include "pickcell/core/food/inertia_vector.hpp"

#include <gtest/gtest.h>

#include "../../food_test_constants.hpp"
#include "food_images.hpp"
#include "pickcell/core/errors.hpp"
#include "pickcell/core/food/product_blobs.hpp"

namespace pickcell::food {
namespace {

using test::fill;
using test::placed;

using pickcell::test::kDeg;
constexpr double kBlobPxPerM = 2000.0;

/// The difference of two directions, in [0, π].
double angle_between(double a, double b) {
  const double d = wrap_angle(a - b);
  return std::min(d, 2.0 * M_PI - d);
}

/// The one region of a frame with the outline drawn at the pose.
Blob drawn(const Polygon2& outline, Vec2 at_px, double angle_rad) {
  cv::Mat binary = cv::Mat::zeros(480, 640, CV_8UC1);
  fill(binary, placed(outline, kBlobPxPerM, at_px, angle_rad), 255);
  const auto blobs = find_blobs(binary, 10);
  EXPECT_EQ(blobs.size(), 1u);
  return blobs.at(0);
}

TEST(InertiaVector, PointsFromTheCentreOfMassTowardsTheTrapezoidsNarrowEnd) {
  const FoodDims d = standard_dims(FoodProduct::kTrapezoid);
  const Polygon2 outline = product_outline(FoodProduct::kTrapezoid, d);
  // Off-line, on the model: the centroid lies h(b + 2 b1) / (3 (b + b1)) from
  // the base, and the base sits at x = −h/2.
  const PlanarVector model = inertia_vector(outline);
  const double from_base =
      d.length_m * (d.width_m + 2 * d.narrow_m) / (3 * (d.width_m + d.narrow_m));
  EXPECT_NEAR(model.origin.x(), -0.5 * d.length_m + from_base, 1e-9);
  EXPECT_NEAR(model.origin.y(), 0.0, 1e-9);
  EXPECT_LT(angle_between(model.angle_rad, 0.0), 1e-6);  // +x: towards b1

  // On-line, on images at any orientation: the same vector, turned.
  for (double deg : {0.0, 37.0, 150.0, 181.0, 275.0, 359.0}) {
    const Vec2 at(320.0, 240.0);
    const Blob blob = drawn(outline, at, deg * kDeg);
    const PlanarVector v = inertia_vector(blob.moments);
    EXPECT_LT(angle_between(v.angle_rad, deg * kDeg), 1.0 * kDeg) << deg;
    const double c = std::cos(deg * kDeg), s = std::sin(deg * kDeg);
    const Vec2 expected = at + kBlobPxPerM * Vec2(c * model.origin.x() - s * model.origin.y(),
                                                  s * model.origin.x() + c * model.origin.y());
    EXPECT_LT((v.origin - expected).norm(), 0.6) << deg;
  }
}

TEST(InertiaVector, FollowsTheBurgersLongAxis) {
  const Polygon2 outline =
      product_outline(FoodProduct::kBurger, standard_dims(FoodProduct::kBurger));
  for (double deg : {10.0, 95.0, 200.0}) {
    const PlanarVector v = inertia_vector(drawn(outline, {300.0, 250.0}, deg * kDeg).moments);
    // An ellipse has no preferred end: the axis is what is measured.
    const double axis_error = std::min(angle_between(v.angle_rad, deg * kDeg),
                                       angle_between(v.angle_rad, deg * kDeg + M_PI));
    EXPECT_LT(axis_error, 0.5 * kDeg) << deg;
    EXPECT_LT((v.origin - Vec2(300.0, 250.0)).norm(), 0.5);
  }
}

TEST(InertiaVector, ADirectionDoesNotDependOnTheOutlinesWinding) {
  Polygon2 outline =
      product_outline(FoodProduct::kTrapezoid, standard_dims(FoodProduct::kTrapezoid));
  const PlanarVector ccw = inertia_vector(outline);
  std::reverse(outline.begin(), outline.end());
  const PlanarVector cw = inertia_vector(outline);
  EXPECT_LT(angle_between(ccw.angle_rad, cw.angle_rad), 1e-9);
  EXPECT_LT((ccw.origin - cw.origin).norm(), 1e-12);
}

TEST(InertiaVector, RefusesAShapeWithoutArea) {
  EXPECT_THROW(inertia_vector(cv::Moments()), InvalidInput);
  EXPECT_THROW(inertia_vector(Polygon2{{0, 0}, {1, 0}}), InvalidInput);
}

}  // namespace
}  // namespace pickcell::food

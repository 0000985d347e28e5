#include "pickcell/core/food/grasp_vector.hpp"

#include <gtest/gtest.h>

#include "../../food_test_constants.hpp"
#include "food_images.hpp"
#include "pickcell/core/errors.hpp"
#include "pickcell/core/food/product_finder.hpp"

namespace pickcell::food {
namespace {

using pickcell::test::kDeg;

Vec2 unit(double a) { return {std::cos(a), std::sin(a)}; }

TEST(GraspVector, RayExitMeasuresToTheFirstEdge) {
  const Polygon2 square{{-1, -1}, {1, -1}, {1, 1}, {-1, 1}};
  EXPECT_NEAR(*ray_exit(square, {0, 0}, {1, 0}), 1.0, 1e-12);
  EXPECT_NEAR(*ray_exit(square, {0.5, 0}, {-1, 0}), 1.5, 1e-12);
  EXPECT_NEAR(*ray_exit(square, {0, 0}, unit(45 * kDeg)), std::sqrt(2.0), 1e-12);
  EXPECT_FALSE(ray_exit(square, {3, 0}, {1, 0}).has_value());
}

/// The three reaches of a grasp's fingers on the outline.
std::array<double, 3> reaches(const Polygon2& outline, const Vec2& centre, double angle) {
  std::array<double, 3> r{};
  for (int k = 0; k < 3; ++k) r[k] = *ray_exit(outline, centre, unit(angle + k * 120 * kDeg));
  return r;
}

TEST(GraspVector, TheOfflineGraspTouchesWithAllThreeFingersAtOnce) {
  for (FoodProduct product : {FoodProduct::kBurger, FoodProduct::kTrapezoid, FoodProduct::kFillet,
                              FoodProduct::kChickenBreast}) {
    const Polygon2 outline = product_outline(product, standard_dims(product));
    const PlanarVector inertia = inertia_vector(outline);
    const ProductGrasp g = offline_grasp(outline, 90 * kDeg);
    const PlanarVector vg = online_grasp(inertia, g, 1.0);  // the model's own frame
    const auto r = reaches(outline, vg.origin, vg.angle_rad);
    EXPECT_NEAR(r[0], g.ring_radius_m, 1e-7) << to_string(product);
    EXPECT_NEAR(r[1], g.ring_radius_m, 1e-7) << to_string(product);
    EXPECT_NEAR(r[2], g.ring_radius_m, 1e-7) << to_string(product);
    EXPECT_TRUE(contains(outline, vg.origin));
  }
}

TEST(GraspVector, AnEllipsesGraspLiesOnItsMinorAxis) {
  // Fingers at 90°, 210° and 330° from the long axis are symmetric about the
  // minor axis: the centre moves only along it, away from the first finger.
  const Polygon2 outline =
      product_outline(FoodProduct::kBurger, standard_dims(FoodProduct::kBurger), 720);
  const ProductGrasp g = offline_grasp(outline, 90 * kDeg);
  EXPECT_NEAR(g.deviation_m.x(), 0.0, 1e-6);
  EXPECT_LT(std::abs(g.deviation_m.y()), 0.02);
  EXPECT_GT(std::abs(g.deviation_m.y()), 1e-3);
}

TEST(GraspVector, TheOnlineGraspTurnsWithTheProduct) {
  // A trapezoid drawn at a pose: the grasp vector measured on its image is the
  // model's grasp moved by the same pose (eq. 1 with V_d in the product frame).
  const FoodProduct product = FoodProduct::kTrapezoid;
  const Polygon2 outline = product_outline(product, standard_dims(product));
  const ProductGrasp g = standard_grasp(product);
  const PlanarVector model = online_grasp(inertia_vector(outline), g, 1.0);
  VisionSettings settings;
  settings.product = product;
  settings.bounds = GreyBounds{0, 128};
  for (double deg : {0.0, 64.0, 199.0, 301.0}) {
    cv::Mat grey = test::light_table();
    const Vec2 at(330.0, 230.0);
    test::fill(grey, test::placed(outline, settings.px_per_m, at, deg * kDeg), 60);
    const VisionResult found = find_products(grey, settings, g);
    ASSERT_EQ(found.products.size(), 1u);
    const PlanarVector& vg = found.products[0].grasp_px;
    const double c = std::cos(deg * kDeg), s = std::sin(deg * kDeg);
    const Vec2 expected =
        at + settings.px_per_m * Vec2(c * model.origin.x() - s * model.origin.y(),
                                      s * model.origin.x() + c * model.origin.y());
    EXPECT_LT((vg.origin - expected).norm(), 1.0) << deg;
    const double turn = wrap_angle(vg.angle_rad - model.angle_rad - deg * kDeg);
    EXPECT_LT(std::min(turn, 2 * M_PI - turn), 1.0 * kDeg) << deg;
  }
}

TEST(FoodProduct, RefusesDimensionsThatMakeNoOutline) {
  EXPECT_THROW(product_outline(FoodProduct::kBurger, {0.0, 0.07, 0.0}), InvalidInput);
  EXPECT_THROW(product_outline(FoodProduct::kTrapezoid, {0.13, 0.078, 0.08}), InvalidInput);
  EXPECT_THROW(product_outline(FoodProduct::kFillet, {0.19, -1.0, 0.0}), InvalidInput);
  EXPECT_THROW(food_product_from_string("haddock"), InvalidInput);
  EXPECT_EQ(food_product_from_string("chicken_breast"), FoodProduct::kChickenBreast);
}

}  // namespace
}  // namespace pickcell::food

#include "pickcell/core/food/product_finder.hpp"

#include <gtest/gtest.h>

#include "food_images.hpp"
#include "pickcell/core/errors.hpp"

namespace pickcell::food {
namespace {

using test::fill;
using test::placed;

TEST(ProductFinder, FindsProductsOfThePlausibleSizeAndFlagsTheCutOnes) {
  const FoodProduct product = FoodProduct::kBurger;
  const Polygon2 burger = product_outline(product, standard_dims(product));
  VisionSettings settings;
  settings.product = product;
  settings.px_per_m = 1500.0;
  cv::Mat grey = test::light_table();
  fill(grey, placed(burger, 1500.0, {120, 110}, 0.4), 70);
  fill(grey, placed(burger, 1500.0, {470, 120}, 2.2), 75);
  fill(grey, placed(burger, 1500.0, {15, 380}, 1.0), 72);  // cut by the left edge
  // Two touching burgers, end to end: one region of twice the area, cut in two.
  fill(grey, placed(burger, 1500.0, {330, 360}, 0.0), 70);
  fill(grey, placed(burger, 1500.0, {330 + 1500 * 0.105, 360}, 0.0), 70);
  cv::circle(grey, {600, 440}, 6, 70, cv::FILLED);  // a crumb
  test::add_noise(grey, 7.0, 21);

  const VisionResult found = find_products(grey, settings, standard_grasp(product));
  EXPECT_LT(found.bounds.lower, found.bounds.upper);
  ASSERT_EQ(found.products.size(), 5u);
  EXPECT_TRUE(found.unsplit.empty());
  int cut = 0, split = 0;
  for (const FoundProduct& p : found.products) {
    if (p.touches_border) {
      ++cut;
      continue;
    }
    if (p.split) {
      // Each half of the pair: its own burger's centre, the axis along x.
      ++split;
      const bool left = (p.inertia_px.origin - Vec2(330, 360)).norm() < 2.0;
      const bool right = (p.inertia_px.origin - Vec2(330 + 1500 * 0.105, 360)).norm() < 2.0;
      EXPECT_TRUE(left || right) << p.inertia_px.origin.transpose();
      EXPECT_LT(std::abs(std::sin(p.inertia_px.angle_rad)), std::sin(2.0 * M_PI / 180.0));
      continue;
    }
    const double standard_px = polygon_area(burger) * 1500.0 * 1500.0;
    EXPECT_NEAR(p.area_px, standard_px, 0.03 * standard_px);
    const bool first = (p.inertia_px.origin - Vec2(120, 110)).norm() < 1.0;
    const bool second = (p.inertia_px.origin - Vec2(470, 120)).norm() < 1.0;
    EXPECT_TRUE(first || second);
    // The grasp centre lies on the product, its ring radius off the centre.
    EXPECT_LT((p.grasp_px.origin - p.inertia_px.origin).norm(), 0.02 * 1500.0);
  }
  EXPECT_EQ(cut, 1);
  EXPECT_EQ(split, 2);
}

TEST(ProductFinder, SaysWhenTheHistogramHasNoProduct) {
  cv::Mat grey = test::light_table(320, 240);
  test::add_noise(grey, 5.0, 2);
  VisionSettings settings;
  EXPECT_THROW(find_products(grey, settings, standard_grasp(FoodProduct::kBurger)), InvalidInput);
  settings.bounds = GreyBounds{0, 100};  // given bounds: an empty frame is no error
  EXPECT_TRUE(find_products(grey, settings, standard_grasp(FoodProduct::kBurger)).products.empty());
}

TEST(ProductFinder, RefusesSettingsOutOfRange) {
  VisionSettings settings;
  settings.px_per_m = 0.0;
  EXPECT_THROW(validate(settings), InvalidInput);
  settings = {};
  settings.min_area_share = 1.2;
  EXPECT_THROW(validate(settings), InvalidInput);
  settings = {};
  settings.max_pair_share = 0.9;
  EXPECT_THROW(validate(settings), InvalidInput);
  settings = {};
  settings.bounds = GreyBounds{200, 100};
  EXPECT_THROW(validate(settings), InvalidInput);
}

}  // namespace
}  // namespace pickcell::food

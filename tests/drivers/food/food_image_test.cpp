#include "pickcell/drivers/sim/food/food_image.hpp"

#include <gtest/gtest.h>

#include "../../food_test_constants.hpp"
#include "pickcell/core/errors.hpp"
#include "pickcell/core/food/grey_threshold.hpp"
#include "pickcell/core/food/product_finder.hpp"

namespace pickcell::sim::food {
namespace {

using namespace pickcell::food;

using pickcell::test::kDeg;

double angle_between(double a, double b) {
  const double d = wrap_angle(a - b);
  return std::min(d, 2 * M_PI - d);
}

/// The camera of these tests: 1.2 px/mm, a 53 × 40 cm field.
CameraView test_view() {
  CameraView view;
  view.px_per_m = 1200.0;
  return view;
}

/// Seeded products of one kind laid apart on the frame.
std::vector<FoodItem> lay_out(FoodProduct product, const CameraView& view, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> turn(0.0, 2 * M_PI);
  std::vector<FoodItem> items;
  for (const Vec2& px :
       {Vec2(130, 120), Vec2(330, 130), Vec2(520, 140), Vec2(220, 350), Vec2(450, 350)}) {
    FoodItem item = make_food_item(product, FoodSpread{}, rng);
    item.at_m = image_to_belt(view, px);
    item.angle_rad = turn(rng);
    items.push_back(item);
  }
  return items;
}

/// The product's and the belt's modes of the frame's histogram, and the
/// spread of each about its mode: their separation in spreads.
double contrast(const cv::Mat& grey, const cv::Mat& product_mask) {
  cv::Scalar mp, sp, mb, sb;
  cv::meanStdDev(grey, mp, sp, product_mask);
  cv::Mat belt;
  cv::bitwise_not(product_mask, belt);
  cv::meanStdDev(grey, mb, sb, belt);
  return std::abs(mb[0] - mp[0]) / (sp[0] + sb[0]);
}

cv::Mat mask_of(const std::vector<FoodItem>& items, const CameraView& view) {
  cv::Mat mask = cv::Mat::zeros(view.rows, view.cols, CV_8U);
  for (const FoodItem& item : items) {
    std::vector<cv::Point> poly;
    for (const Vec2& p : belt_outline(item)) {
      const Vec2 px = belt_to_image(view, p);
      poly.emplace_back(static_cast<int>(px.x()), static_cast<int>(px.y()));
    }
    cv::fillPoly(mask, std::vector<std::vector<cv::Point>>{poly}, 255);
  }
  cv::erode(mask, mask, cv::Mat(), cv::Point(-1, -1), 6);  // the flat middle only
  return mask;
}

TEST(FoodImage, TheLightTableGivesMoreContrastThanFluorescentLight) {
  const CameraView view = test_view();
  for (FoodProduct product : {FoodProduct::kBurger, FoodProduct::kTrapezoid}) {
    const auto items = lay_out(product, view, 3);
    const cv::Mat mask = mask_of(items, view);
    const double table = contrast(render_food_image(items, Lighting::kLightTable, view, 1), mask);
    const double belt =
        contrast(render_food_image(items, Lighting::kFluorescentBelt, view, 1), mask);
    EXPECT_GT(table, 1.5 * belt) << to_string(product);
    EXPECT_GT(belt, 1.0) << to_string(product);  // still two clear modes (Fig. 5)
  }
}

TEST(FoodImage, TheFluorescentBeltHasAGradientAcrossTheFrame) {
  const CameraView view = test_view();
  const cv::Mat grey = render_food_image({}, Lighting::kFluorescentBelt, view, 2);
  const double left = cv::mean(grey(cv::Rect(0, 200, 40, 80)))[0];
  const double right = cv::mean(grey(cv::Rect(600, 200, 40, 80)))[0];
  EXPECT_GT(right - left, 25.0);
  const cv::Mat table = render_food_image({}, Lighting::kLightTable, view, 2);
  EXPECT_LT(std::abs(cv::mean(table(cv::Rect(0, 200, 40, 80)))[0] -
                     cv::mean(table(cv::Rect(600, 200, 40, 80)))[0]),
            5.0);
}

TEST(FoodImage, TheVisionMeasuresTheRenderedProductsUnderBothLightings) {
  const CameraView view = test_view();
  for (Lighting lighting : {Lighting::kLightTable, Lighting::kFluorescentBelt}) {
    for (FoodProduct product : {FoodProduct::kBurger, FoodProduct::kTrapezoid}) {
      const auto items = lay_out(product, view, 5);
      const cv::Mat grey = render_food_image(items, lighting, view, 9);
      VisionSettings settings;
      settings.product = product;
      settings.px_per_m = view.px_per_m;
      const VisionResult found = find_products(grey, settings, standard_grasp(product));
      ASSERT_EQ(found.products.size(), items.size())
          << to_string(lighting) << " " << to_string(product);
      for (const FoodItem& item : items) {
        // The item's own outline, measured the same way, in pixels.
        Polygon2 px;
        for (const Vec2& p : belt_outline(item)) px.push_back(belt_to_image(view, p));
        const PlanarVector truth = inertia_vector(px);
        const FoundProduct* nearest = nullptr;
        for (const FoundProduct& p : found.products)
          if (!nearest || (p.inertia_px.origin - truth.origin).norm() <
                              (nearest->inertia_px.origin - truth.origin).norm())
            nearest = &p;
        EXPECT_LT((nearest->inertia_px.origin - truth.origin).norm(), 1.5)
            << to_string(lighting) << " " << to_string(product);
        // The trapezoid's vector has a direction; the burger's only an axis.
        const double error =
            product == FoodProduct::kTrapezoid
                ? angle_between(nearest->inertia_px.angle_rad, truth.angle_rad)
                : std::min(angle_between(nearest->inertia_px.angle_rad, truth.angle_rad),
                           angle_between(nearest->inertia_px.angle_rad, truth.angle_rad + M_PI));
        EXPECT_LT(error, 3.0 * kDeg) << to_string(lighting) << " " << to_string(product);
        EXPECT_NEAR(nearest->area_px, polygon_area(px), 0.06 * polygon_area(px));
      }
    }
  }
}

TEST(FoodImage, ProductsVaryAboutTheirModelBySeed) {
  std::mt19937_64 rng(17);
  FoodSpread spread;
  spread.size_sd = 0.05;
  double sum = 0.0, sum2 = 0.0;
  const int n = 400;
  for (int i = 0; i < n; ++i) {
    const FoodItem item = make_food_item(FoodProduct::kBurger, spread, rng);
    const double r = item.dims.width_m / standard_dims(FoodProduct::kBurger).width_m - 1.0;
    sum += r;
    sum2 += r * r;
  }
  const double mean = sum / n, sd = std::sqrt(sum2 / n - mean * mean);
  EXPECT_NEAR(mean, 0.0, 0.01);
  EXPECT_NEAR(sd, 0.05, 0.008);
  // The same seed, the same image.
  const CameraView view = test_view();
  const auto items = lay_out(FoodProduct::kFillet, view, 8);
  const cv::Mat a = render_food_image(items, Lighting::kLightTable, view, 4);
  const cv::Mat b = render_food_image(items, Lighting::kLightTable, view, 4);
  EXPECT_EQ(cv::norm(a, b, cv::NORM_INF), 0.0);
  EXPECT_THROW(lighting_from_string("candle"), InvalidInput);
}

}  // namespace
}  // namespace pickcell::sim::food

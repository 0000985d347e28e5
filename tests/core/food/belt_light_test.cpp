#include "pickcell/core/food/belt_light.hpp"

#include <gtest/gtest.h>

#include "food_images.hpp"
#include "pickcell/core/errors.hpp"

namespace pickcell::food {
namespace {

using test::add_noise;
using test::fill;
using test::placed;

/// Lamps to one side and a radial falloff: 25% more light across the frame,
/// 8% less in the corners (what the food sim renders under fluorescent light).
double lamp(int x, int y, int cols, int rows) {
  const double cx = 0.5 * cols, cy = 0.5 * rows,
               r = std::hypot(x - cx, y - cy) / std::hypot(cx, cy);
  return 190.0 * (0.85 + 0.25 * x / cols) * (1.0 - 0.08 * r * r);
}

/// Burgers at 0.7 of the belt's grey under the same lamps, two cut by the border.
cv::Mat lit_frame(cv::Mat& products) {
  const int cols = 640, rows = 480;
  products = cv::Mat::zeros(rows, cols, CV_8UC1);
  const Polygon2 burger =
      product_outline(FoodProduct::kBurger, standard_dims(FoodProduct::kBurger));
  for (const auto& [x, y, a] : {std::tuple{15.0, 200.0, 1.4},
                                {400.0, 8.0, 0.1},
                                {200.0, 300.0, 0.7},
                                {480.0, 300.0, 2.0},
                                {300.0, 130.0, 2.9}})
    fill(products, placed(burger, 1500.0, {x, y}, a), 255);
  cv::Mat grey(rows, cols, CV_8UC1);
  for (int y = 0; y < rows; ++y)
    for (int x = 0; x < cols; ++x)
      grey.at<std::uint8_t>(y, x) = cv::saturate_cast<std::uint8_t>(
          lamp(x, y, cols, rows) * (products.at<std::uint8_t>(y, x) ? 0.7 : 1.0));
  add_noise(grey, 3.0, 21);
  return grey;
}

TEST(BeltLight, FollowsALampGradientUnderTheProducts) {
  cv::Mat products;
  const cv::Mat grey = lit_frame(products);
  const auto light = estimate_belt_light(grey);
  ASSERT_TRUE(light.has_value());
  // Under the products too: the fit is the belt's, not pulled towards them.
  double worst = 0.0;
  for (int y = 0; y < grey.rows; y += 8)
    for (int x = 0; x < grey.cols; x += 8)
      worst = std::max(worst, std::abs(belt_grey(*light, x, y, grey.cols, grey.rows) /
                                           lamp(x, y, grey.cols, grey.rows) -
                                       1.0));
  EXPECT_LT(worst, 0.01);
  EXPECT_LT(light->belt_cells, light->cells);  // the products' cells left out
  EXPECT_GT(light->belt_cells, light->cells / 2);
}

TEST(BeltLight, FlatteningSeparatesTheBeltFromProductsAcrossTheGradient) {
  cv::Mat products;
  const cv::Mat grey = lit_frame(products);
  const cv::Mat flat = flatten(grey, *estimate_belt_light(grey));
  cv::Mat belt;
  cv::bitwise_not(products, belt);
  cv::erode(belt, belt, cv::Mat(), cv::Point(-1, -1), 2);
  double belt_min = 0.0, product_max = 0.0, raw_belt_min = 0.0, raw_product_max = 0.0;
  cv::minMaxLoc(flat, &belt_min, nullptr, nullptr, nullptr, belt);
  cv::minMaxLoc(flat, nullptr, &product_max, nullptr, nullptr, products);
  cv::minMaxLoc(grey, &raw_belt_min, nullptr, nullptr, nullptr, belt);
  cv::minMaxLoc(grey, nullptr, &raw_product_max, nullptr, nullptr, products);
  // As lit, the darkest belt is darker than the brightest product: no bounds
  // keep the one and drop the other. Flattened, a wide gap parts them.
  EXPECT_LT(raw_belt_min, raw_product_max);
  EXPECT_GT(belt_min, product_max + 20);
}

TEST(BeltLight, AnEvenlyLitFrameIsLeftAsItIs) {
  cv::Mat grey = test::light_table();
  add_noise(grey, 4.0, 5);
  const auto light = estimate_belt_light(grey);
  ASSERT_TRUE(light.has_value());
  cv::Mat diff;
  cv::absdiff(flatten(grey, *light), grey, diff);
  double worst = 0.0;
  cv::minMaxLoc(diff, nullptr, &worst);
  EXPECT_LE(worst, 1.0);
}

TEST(BeltLight, NeedsAFrameOfSeveralCellsAndGrey) {
  EXPECT_FALSE(estimate_belt_light(cv::Mat(40, 200, CV_8UC1, cv::Scalar(200))).has_value());
  EXPECT_THROW(estimate_belt_light(cv::Mat(480, 640, CV_8UC3)), InvalidInput);
  EXPECT_THROW(flatten(cv::Mat(), BeltLight{}), InvalidInput);
}

}  // namespace
}  // namespace pickcell::food

#include "pickcell/core/food/grey_threshold.hpp"

#include <gtest/gtest.h>

#include <initializer_list>
#include <tuple>

#include "food_images.hpp"
#include "pickcell/core/errors.hpp"

namespace pickcell::food {
namespace {

using test::add_noise;
using test::fill;
using test::placed;

TEST(GreyThreshold, BinarizesBetweenBothBoundsInclusive) {
  cv::Mat grey(1, 5, CV_8UC1);
  const std::uint8_t levels[] = {9, 10, 50, 90, 91};
  for (int i = 0; i < 5; ++i) grey.at<std::uint8_t>(0, i) = levels[i];
  const cv::Mat binary = binarize(grey, {10, 90});
  EXPECT_EQ(binary.at<std::uint8_t>(0, 0), 0);
  EXPECT_EQ(binary.at<std::uint8_t>(0, 1), 255);
  EXPECT_EQ(binary.at<std::uint8_t>(0, 2), 255);
  EXPECT_EQ(binary.at<std::uint8_t>(0, 3), 255);
  EXPECT_EQ(binary.at<std::uint8_t>(0, 4), 0);
}

TEST(GreyThreshold, RefusesColourImagesAndCrossedBounds) {
  EXPECT_THROW(binarize(cv::Mat(4, 4, CV_8UC3), {0, 10}), InvalidInput);
  EXPECT_THROW(binarize(cv::Mat(), {0, 10}), InvalidInput);
  EXPECT_THROW(binarize(cv::Mat(4, 4, CV_8UC1), {20, 10}), InvalidInput);
  EXPECT_THROW(binarize(cv::Mat(4, 4, CV_8UC1), {-1, 10}), InvalidInput);
  EXPECT_THROW(bounds_from_histogram(cv::Mat(4, 4, CV_16UC1)), InvalidInput);
}

TEST(GreyThreshold, OneModeHasNoProductBounds) {
  cv::Mat grey(120, 160, CV_8UC1, cv::Scalar(180));
  add_noise(grey, 6.0, 3);
  EXPECT_FALSE(bounds_from_histogram(grey).has_value());
}

/// The pixels the bounds keep against the ones drawn as product.
double agreement(const cv::Mat& binary, const cv::Mat& truth) {
  cv::Mat both, either;
  cv::bitwise_and(binary, truth, both);
  cv::bitwise_or(binary, truth, either);
  return static_cast<double>(cv::countNonZero(both)) / cv::countNonZero(either);
}

/// `grey` with `outline` drawn at each (x px, y px, angle) in grey `level`
/// (at 1500 px/m), and the mask of the pixels drawn.
struct Drawn {
  cv::Mat grey, truth;
};
Drawn draw_products(cv::Mat grey, const Polygon2& outline,
                    std::initializer_list<std::tuple<double, double, double>> at, int level) {
  Drawn d{std::move(grey), cv::Mat()};
  d.truth = cv::Mat::zeros(d.grey.size(), CV_8UC1);
  for (const auto& [x, y, a] : at) {
    fill(d.grey, placed(outline, 1500.0, {x, y}, a), level);
    fill(d.truth, placed(outline, 1500.0, {x, y}, a), 255);
  }
  return d;
}

TEST(GreyThreshold, HistogramBoundsSeparateDarkProductsOnALightTable) {
  auto [grey, truth] =
      draw_products(test::light_table(),
                    product_outline(FoodProduct::kBurger, standard_dims(FoodProduct::kBurger)),
                    {{150.0, 140.0, 0.3}, {420.0, 300.0, 2.0}}, 70);
  add_noise(grey, 8.0, 11);
  const auto bounds = bounds_from_histogram(grey);
  ASSERT_TRUE(bounds.has_value());
  EXPECT_LT(bounds->lower, 50);
  EXPECT_GT(bounds->upper, 90);
  EXPECT_LT(bounds->upper, 200);
  EXPECT_GT(agreement(binarize(grey, *bounds), truth), 0.97);
}

TEST(GreyThreshold, HistogramBoundsHoldOnALowContrastBeltWithAGradient) {
  // Fluorescent light on a light belt: the background brightens from 150 to
  // 200 across the frame, the product sits at 105 with a coarse texture.
  cv::Mat gradient(480, 640, CV_8UC1);
  for (int x = 0; x < gradient.cols; ++x) gradient.col(x).setTo(150 + 50 * x / gradient.cols);
  auto [grey, truth] = draw_products(
      gradient, product_outline(FoodProduct::kTrapezoid, standard_dims(FoodProduct::kTrapezoid)),
      {{200.0, 200.0, 1.0}, {470.0, 260.0, 4.0}}, 105);
  add_noise(grey, 9.0, 5);
  const auto bounds = bounds_from_histogram(grey);
  ASSERT_TRUE(bounds.has_value());
  EXPECT_LT(bounds->lower, 85);
  EXPECT_GT(bounds->upper, 125);
  EXPECT_LT(bounds->upper, 150);
  EXPECT_GT(agreement(binarize(grey, *bounds), truth), 0.95);
}

TEST(GreyThreshold, HistogramBoundsHoldWhenTheProductsShareTheLampGradient) {
  // The products reflect the same lamps as the belt: their grey follows the
  // gradient too (about 0.68 of the belt's), so their mode spreads until the
  // valley to the belt's fills in above half its height. The border, all
  // belt, still says where the belt's grey begins.
  cv::Mat belt(480, 640, CV_8UC1), truth = cv::Mat::zeros(480, 640, CV_8UC1);
  for (int x = 0; x < belt.cols; ++x) belt.col(x).setTo(150 + 55 * x / belt.cols);
  const Polygon2 fish = product_outline(FoodProduct::kFillet, standard_dims(FoodProduct::kFillet));
  for (const auto& [x, y, a] : {std::tuple{170.0, 150.0, 0.2}, {470.0, 330.0, 2.9}})
    fill(truth, placed(fish, 1500.0, {x, y}, a), 255);
  cv::Mat grey = belt.clone();
  for (int y = 0; y < grey.rows; ++y)
    for (int x = 0; x < grey.cols; ++x)
      if (truth.at<std::uint8_t>(y, x))
        grey.at<std::uint8_t>(y, x) = static_cast<std::uint8_t>(0.68 * belt.at<std::uint8_t>(y, x));
  add_noise(grey, 6.0, 8);
  const auto bounds = bounds_from_histogram(grey);
  ASSERT_TRUE(bounds.has_value());
  EXPECT_GT(bounds->upper, 0.68 * 195);
  EXPECT_LT(bounds->upper, 150);
  // The brightest product's lit end lies in the belt's darkest grey: some is lost.
  EXPECT_GT(agreement(binarize(grey, *bounds), truth), 0.9);
}

TEST(GreyThreshold, ProductsCutByTheBorderAreNotTakenForTheBelt) {
  // Two burgers the border cuts lay their grey along a sixth of the border:
  // the belt is the border's own mode, not every level the border falls in.
  auto [grey, truth] = draw_products(
      test::light_table(),
      product_outline(FoodProduct::kBurger, standard_dims(FoodProduct::kBurger)),
      {{20.0, 240.0, 1.57}, {320.0, 470.0, 0.0}, {220.0, 150.0, 0.4}, {440.0, 250.0, 2.2}}, 70);
  add_noise(grey, 8.0, 17);
  const auto bounds = bounds_from_histogram(grey);
  ASSERT_TRUE(bounds.has_value());
  EXPECT_GT(bounds->upper, 90);
  EXPECT_LT(bounds->upper, 200);
  EXPECT_GT(agreement(binarize(grey, *bounds), truth), 0.97);
}

}  // namespace
}  // namespace pickcell::food

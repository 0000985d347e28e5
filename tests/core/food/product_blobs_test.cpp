#include "pickcell/core/food/product_blobs.hpp"

#include <gtest/gtest.h>

#include "food_images.hpp"
#include "pickcell/core/errors.hpp"
#include "pickcell/core/food/inertia_vector.hpp"

namespace pickcell::food {
namespace {

TEST(ProductBlobs, KeepsRegionsAboveTheMinimumAndFlagsTheBorder) {
  cv::Mat binary = cv::Mat::zeros(480, 640, CV_8UC1);
  cv::circle(binary, {200, 200}, 40, 255, cv::FILLED);             // 5000 px
  cv::rectangle(binary, {400, 300}, {459, 339}, 255, cv::FILLED);  // 60 × 40
  cv::circle(binary, {100, 400}, 2, 255, cv::FILLED);              // debris
  cv::circle(binary, {630, 50}, 30, 255, cv::FILLED);              // cut by the right edge
  const auto blobs = find_blobs(binary, 100);
  ASSERT_EQ(blobs.size(), 3u);
  // Largest first.
  EXPECT_GT(blobs[0].area_px, blobs[1].area_px);
  EXPECT_GT(blobs[1].area_px, blobs[2].area_px);
  int cut = 0;
  for (const Blob& b : blobs) {
    const PlanarVector v = inertia_vector(b.moments);
    if (b.touches_border) {
      ++cut;
      EXPECT_EQ(b.box_px.x + b.box_px.width, 640);
      continue;
    }
    if (b.area_px == 2400.0) {
      EXPECT_NEAR(v.origin.x(), 429.5, 1e-9);
      EXPECT_NEAR(v.origin.y(), 319.5, 1e-9);
    } else {
      EXPECT_NEAR(v.origin.x(), 200.0, 1e-9);
      EXPECT_NEAR(v.origin.y(), 200.0, 1e-9);
      EXPECT_NEAR(b.area_px, M_PI * 40 * 40, 0.02 * M_PI * 40 * 40);
    }
    // The contour runs round the region's box.
    double min_x = 1e9, max_x = -1e9;
    for (const Vec2& p : b.contour_px) {
      min_x = std::min(min_x, p.x());
      max_x = std::max(max_x, p.x());
    }
    EXPECT_EQ(min_x, b.box_px.x);
    EXPECT_EQ(max_x, b.box_px.x + b.box_px.width - 1);
  }
  EXPECT_EQ(cut, 1);
}

TEST(ProductBlobs, RefusesAnImageOfAnotherType) {
  EXPECT_THROW(find_blobs(cv::Mat(10, 10, CV_32FC1), 1), InvalidInput);
  EXPECT_THROW(find_blobs(cv::Mat(), 1), InvalidInput);
}

}  // namespace
}  // namespace pickcell::food

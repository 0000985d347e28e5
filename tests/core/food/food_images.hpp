#pragma once
// Test images for the food vision: product outlines placed on a belt frame and
// filled, with seeded texture and noise. Mechanism-free on purpose (the food
// sim's renderer comes with its lighting models): these only need known
// geometry under the pixels.

#include <cmath>
#include <opencv2/imgproc.hpp>
#include <random>
#include <vector>

#include "pickcell/core/food/food_product.hpp"
#include "pickcell/core/food/inertia_vector.hpp"

namespace pickcell::food::test {

/// A product's outline placed in the image: rotated by `angle_rad` (from +x
/// towards +y) about the product frame's origin, then moved to `at_px`.
inline Polygon2 placed(const Polygon2& outline_m, double px_per_m, Vec2 at_px, double angle_rad) {
  const double c = std::cos(angle_rad), s = std::sin(angle_rad);
  Polygon2 out;
  for (const Vec2& p : outline_m) {
    const Vec2 q = p * px_per_m;
    out.emplace_back(at_px.x() + c * q.x() - s * q.y(), at_px.y() + s * q.x() + c * q.y());
  }
  return out;
}

/// Fills the polygon (sub-pixel vertices, 8 fractional bits) with `grey`.
inline void fill(cv::Mat& image, const Polygon2& polygon_px, int grey) {
  std::vector<cv::Point> points;
  for (const Vec2& p : polygon_px)
    points.emplace_back(static_cast<int>(std::lround(p.x() * 256.0)),
                        static_cast<int>(std::lround(p.y() * 256.0)));
  const std::vector<std::vector<cv::Point>> polys{points};
  cv::fillPoly(image, polys, cv::Scalar(grey), cv::LINE_8, 8);
}

/// Adds seeded Gaussian noise of `sigma` grey levels, saturating.
inline void add_noise(cv::Mat& image, double sigma, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0.0, sigma);
  for (int y = 0; y < image.rows; ++y)
    for (int x = 0; x < image.cols; ++x) {
      auto& v = image.at<std::uint8_t>(y, x);
      v = cv::saturate_cast<std::uint8_t>(v + noise(rng));
    }
}

/// A light-table frame: bright background, dark products.
inline cv::Mat light_table(int cols = 640, int rows = 480) {
  return cv::Mat(rows, cols, CV_8UC1, cv::Scalar(215));
}

}  // namespace pickcell::food::test

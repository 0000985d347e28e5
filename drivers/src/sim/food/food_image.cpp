#include "pickcell/drivers/sim/food/food_image.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <random>

#include "pickcell/core/errors.hpp"

namespace pickcell::sim::food {
namespace {

/// The camera's response: grey level per unit of light reaching it.
constexpr double kGain = 240.0;
/// Light through the light table's belt (relative) and the belt's
/// reflectance under the lamps.
constexpr double kTableLight = 0.97;
constexpr double kBeltReflectance = 0.78;
/// The product's attenuation of the table's light: a 12 mm product passes 20%.
constexpr double kAttenuation_per_m = 134.0;
/// The rounded edge: the thickness reaches its full value this far in, as a
/// share of the thickness.
constexpr double kEdgeShare = 0.6;

double reflectance(FoodProduct product) {
  switch (product) {
    case FoodProduct::kBurger:
      return 0.40;  // browned mince
    case FoodProduct::kChickenBreast:
      return 0.50;
    case FoodProduct::kTrapezoid:
    case FoodProduct::kFillet:
      return 0.52;  // white fish on a light belt: the lowest contrast
  }
  return 0.5;
}

/// The fluorescent lamps hang off to one side: 25% more light across the frame.
double lamp_light(int x, int cols) { return 0.85 + 0.25 * x / cols; }

/// Smooth seeded noise of unit spread over `size`, features about `scale_px` wide.
cv::Mat smooth_noise(cv::Size size, double scale_px, std::mt19937_64& rng) {
  cv::Mat n(size, CV_32F);
  std::normal_distribution<float> unit(0.0f, 1.0f);
  for (int y = 0; y < n.rows; ++y)
    for (int x = 0; x < n.cols; ++x) n.at<float>(y, x) = unit(rng);
  cv::GaussianBlur(n, n, cv::Size(), std::max(0.5, scale_px));
  cv::Scalar mean, sd;
  cv::meanStdDev(n, mean, sd);
  if (sd[0] > 0.0) n = (n - mean[0]) / sd[0];
  return n;
}

/// The light reaching each pixel of the bare belt.
cv::Mat background(Lighting lighting, const CameraView& view, std::mt19937_64& rng) {
  cv::Mat light(view.rows, view.cols, CV_32F);
  const double cx = 0.5 * view.cols, cy = 0.5 * view.rows, r0 = std::hypot(cx, cy);
  for (int y = 0; y < view.rows; ++y)
    for (int x = 0; x < view.cols; ++x) {
      const double r = std::hypot(x - cx, y - cy) / r0;
      if (lighting == Lighting::kLightTable) {
        light.at<float>(y, x) = static_cast<float>(kTableLight * (1.0 - 0.05 * r * r));
      } else {
        const double lamp = lamp_light(x, view.cols);
        light.at<float>(y, x) = static_cast<float>(kBeltReflectance * lamp * (1.0 - 0.08 * r * r));
      }
    }
  // The belt's weave, faint.
  const cv::Mat weave = smooth_noise(light.size(), 1.0, rng);
  light = light.mul(1.0 + 0.015 * weave);
  return light;
}

}  // namespace

std::string_view to_string(Lighting lighting) {
  return lighting == Lighting::kLightTable ? "light_table" : "fluorescent";
}

Lighting lighting_from_string(std::string_view name) {
  if (name == "light_table") return Lighting::kLightTable;
  if (name == "fluorescent") return Lighting::kFluorescentBelt;
  throw InvalidInput("unknown lighting \"" + std::string(name) +
                     "\"; use light_table or fluorescent");
}

Vec2 belt_to_image(const CameraView& view, const Vec2& belt_m) {
  return (belt_m - view.origin_m) * view.px_per_m;
}

Vec2 image_to_belt(const CameraView& view, const Vec2& image_px) {
  return view.origin_m + image_px / view.px_per_m;
}

cv::Mat render_food_image(const std::vector<FoodItem>& items, Lighting lighting,
                          const CameraView& view, std::uint64_t seed) {
  if (view.cols < 16 || view.rows < 16 || view.cols > 8192 || view.rows > 8192 ||
      !(view.px_per_m >= 100.0 && view.px_per_m <= 1e5))
    throw InvalidInput("the camera view must be 16 to 8192 pixels a side at 0.1 to 100 px/mm");
  std::mt19937_64 rng(seed);
  cv::Mat light = background(lighting, view, rng);
  const cv::Rect frame(0, 0, view.cols, view.rows);
  for (const FoodItem& item : items) {
    // The product's footprint, with a margin for the blur of the texture.
    std::vector<cv::Point> polygon;
    for (const Vec2& p : belt_outline(item)) {
      const Vec2 px = belt_to_image(view, p);
      polygon.emplace_back(static_cast<int>(std::lround(px.x() * 256.0)),
                           static_cast<int>(std::lround(px.y() * 256.0)));
    }
    cv::Rect box = cv::boundingRect(polygon);
    box = cv::Rect(box.x / 256 - 2, box.y / 256 - 2, box.width / 256 + 5, box.height / 256 + 5);
    const cv::Rect clipped = box & frame;
    if (clipped.empty()) continue;
    cv::Mat mask = cv::Mat::zeros(box.size(), CV_8U);
    for (cv::Point& p : polygon) p -= cv::Point(box.x * 256, box.y * 256);
    cv::fillPoly(mask, std::vector<std::vector<cv::Point>>{polygon}, 255, cv::LINE_8, 8);
    cv::Mat inside_px;
    cv::distanceTransform(mask, inside_px, cv::DIST_L2, 3);
    std::mt19937_64 texture_rng(item.texture_seed);
    const double px_per_mm = view.px_per_m * 1e-3;
    const cv::Mat coarse = smooth_noise(box.size(), 6.0 * px_per_mm, texture_rng);
    const cv::Mat fine = smooth_noise(box.size(), 1.2 * px_per_mm, texture_rng);
    const double edge_m = kEdgeShare * item.thickness_m;
    const double rho = reflectance(item.product);
    for (int y = clipped.y; y < clipped.y + clipped.height; ++y)
      for (int x = clipped.x; x < clipped.x + clipped.width; ++x) {
        const int by = y - box.y, bx = x - box.x;
        if (!mask.at<std::uint8_t>(by, bx)) continue;
        const double d_m = inside_px.at<float>(by, bx) / view.px_per_m;
        // A rounded edge: a quarter circle from nothing to the full thickness.
        const double u = std::min(1.0, d_m / edge_m);
        const double shape = std::sqrt(std::max(0.0, 1.0 - (1.0 - u) * (1.0 - u)));
        const double texture = 0.7 * coarse.at<float>(by, bx) + 0.3 * fine.at<float>(by, bx);
        float& l = light.at<float>(y, x);
        if (lighting == Lighting::kLightTable) {
          const double t = item.thickness_m * shape * (1.0 + 0.12 * texture);
          l = static_cast<float>(l * std::exp(-kAttenuation_per_m * std::max(0.0, t)));
        } else {
          // Lambert on the rounded edge: the surface turns away from the lamps.
          const double slope = u < 1.0 ? (1.0 - u) / std::max(1e-3, shape) : 0.0;
          const double shade = 1.0 / std::sqrt(1.0 + slope * slope * 0.25);
          l = static_cast<float>(lamp_light(x, view.cols) * rho * (1.0 + 0.10 * texture) * shade);
        }
      }
  }
  // The sensor: read noise and shot noise, then 8 bits.
  cv::Mat grey(view.rows, view.cols, CV_8U);
  std::normal_distribution<double> unit(0.0, 1.0);
  for (int y = 0; y < view.rows; ++y)
    for (int x = 0; x < view.cols; ++x) {
      const double g = kGain * light.at<float>(y, x);
      const double sigma = std::sqrt(1.5 * 1.5 + 0.02 * std::max(0.0, g));
      grey.at<std::uint8_t>(y, x) = cv::saturate_cast<std::uint8_t>(g + sigma * unit(rng));
    }
  return grey;
}

}  // namespace pickcell::sim::food

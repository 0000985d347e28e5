#include "pickcell/core/food/food_product.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <utility>
#include <vector>

#include "pickcell/core/errors.hpp"

namespace pickcell::food {
namespace {

constexpr std::array<std::pair<FoodProduct, std::string_view>, 4> kNames{{
    {FoodProduct::kBurger, "burger"},
    {FoodProduct::kTrapezoid, "trapezoid"},
    {FoodProduct::kFillet, "fillet"},
    {FoodProduct::kChickenBreast, "chicken_breast"},
}};

/// A spindle symmetric about x: half-width w(t) ∝ sin(πt)^sharpness ·
/// (1 − taper·t) along t ∈ [0, 1] from the head (−x) to the tail (+x),
/// scaled so that its widest point is `width`.
Polygon2 spindle(double length, double width, double sharpness, double taper, int points) {
  const int half = std::max(8, points / 2);
  std::vector<double> w(half + 1);
  for (int i = 0; i <= half; ++i) {
    const double t = static_cast<double>(i) / half;
    w[i] = std::pow(std::sin(M_PI * t), sharpness) * (1.0 - taper * t);
  }
  const double widest = *std::max_element(w.begin(), w.end());
  Polygon2 outline;
  // Counter-clockwise (x right, y down seen from above: y up in the math
  // sense): the lower edge head to tail, then the upper edge back.
  for (int i = 0; i <= half; ++i) {
    const double t = static_cast<double>(i) / half;
    outline.emplace_back((t - 0.5) * length, -0.5 * width * w[i] / widest);
  }
  for (int i = half - 1; i >= 1; --i) {
    const double t = static_cast<double>(i) / half;
    outline.emplace_back((t - 0.5) * length, 0.5 * width * w[i] / widest);
  }
  return outline;
}

/// cos and sin of 2πi/points for i = 0 .. points − 1: every sim product's
/// ellipse has the same angles, and their sincos had been a twelfth of the
/// food sim's time. Kept per thread (the cells run in threads of their own).
const std::vector<std::pair<double, double>>& unit_circle(int points) {
  thread_local std::vector<std::pair<double, double>> circle;
  if (static_cast<int>(circle.size()) != points) {
    circle.clear();
    circle.reserve(static_cast<std::size_t>(points));
    for (int i = 0; i < points; ++i) {
      const double a = 2.0 * M_PI * i / points;
      circle.emplace_back(std::cos(a), std::sin(a));
    }
  }
  return circle;
}

}  // namespace

std::string_view to_string(FoodProduct product) {
  for (const auto& [p, name] : kNames)
    if (p == product) return name;
  return "unknown";
}

FoodProduct food_product_from_string(std::string_view name) {
  for (const auto& [p, n] : kNames)
    if (n == name) return p;
  throw InvalidInput("unknown product \"" + std::string(name) +
                     "\"; use burger, trapezoid, fillet or chicken_breast");
}

FoodDims standard_dims(FoodProduct product) {
  switch (product) {
    case FoodProduct::kBurger:
      return {0.112, 0.075, 0.0};
    case FoodProduct::kTrapezoid:
      return {0.1315, 0.078, 0.030};
    case FoodProduct::kFillet:
      return {0.19, 0.062, 0.0};
    case FoodProduct::kChickenBreast:
      return {0.15, 0.095, 0.0};
  }
  return {};
}

double grasp_finger_angle_rad(FoodProduct product) {
  // Chosen off-line on the standard outline (offline_grasp at each angle):
  // the angle whose balanced grasp has the smallest largest contact
  // inclination, so that every contact is as deep in its friction cone as
  // the product allows (grasp_vector_test scans it). The three fingers repeat
  // every 120°, so 60° is also 180° and 300°.
  constexpr double kDeg = M_PI / 180.0;
  switch (product) {
    case FoodProduct::kBurger:
      return 90.0 * kDeg;
    case FoodProduct::kTrapezoid:
      return 50.0 * kDeg;
    case FoodProduct::kFillet:
    case FoodProduct::kChickenBreast:
      return 60.0 * kDeg;
  }
  return 0.0;
}

Polygon2 product_outline(FoodProduct product, const FoodDims& d, int points) {
  if (!(d.length_m > 0.0) || !(d.width_m > 0.0) || !std::isfinite(d.length_m) ||
      !std::isfinite(d.width_m))
    throw InvalidInput("a product's length and width must be positive");
  if (points < 16 || points > 4096) throw InvalidInput("an outline has 16 to 4096 points");
  switch (product) {
    case FoodProduct::kBurger: {
      const std::vector<std::pair<double, double>>& circle = unit_circle(points);
      Polygon2 outline;
      outline.reserve(circle.size());
      for (const auto& [c, s] : circle)
        outline.emplace_back(0.5 * d.length_m * c, 0.5 * d.width_m * s);
      return outline;
    }
    case FoodProduct::kTrapezoid: {
      if (!(d.narrow_m > 0.0) || !(d.narrow_m < d.width_m))
        throw InvalidInput("a trapezoid's b1 must be positive and below b");
      // Base b at x = −h/2, the short side b1 at x = +h/2.
      const double h = 0.5 * d.length_m, b = 0.5 * d.width_m, b1 = 0.5 * d.narrow_m;
      return {{-h, -b}, {h, -b1}, {h, b1}, {-h, b}};
    }
    case FoodProduct::kFillet:
      // A fish fillet is cut behind the collar: its head end is a nearly
      // straight cut with rounded corners, it is widest just behind it (a
      // sixth of its length: sin^0.2 rises that fast), and its flanks run in
      // nearly straight to a thin tail (the taper 1 − t). (The earlier
      // 0.5/0.45 spindle was widest at two fifths of its length, a lemon
      // rather than a fillet; on it the balanced three-finger grasp put both
      // side contacts 37.8° off their fingers' axes, at the edge of μ 0.8's
      // 38.7° cone, and a third of the fillets slipped out: README.)
      return spindle(d.length_m, d.width_m, 0.2, 1.0, points);
    case FoodProduct::kChickenBreast:
      return spindle(d.length_m, d.width_m, 0.45, 0.35, points);
  }
  throw InvalidInput("unknown product");
}

double polygon_area(const Polygon2& polygon) {
  double twice = 0.0;
  for (std::size_t i = 0, n = polygon.size(); i < n; ++i) {
    const Vec2& a = polygon[i];
    const Vec2& b = polygon[(i + 1) % n];
    twice += a.x() * b.y() - b.x() * a.y();
  }
  return 0.5 * std::abs(twice);
}

}  // namespace pickcell::food

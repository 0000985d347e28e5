#include "pickcell/drivers/sim/food/food_scene.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "pickcell/core/errors.hpp"
#include "pickcell/core/plane_vectors.hpp"

namespace pickcell::sim::food {
namespace {

bool segments_cross(const Vec2& p, const Vec2& p2, const Vec2& q, const Vec2& q2) {
  const Vec2 r = p2 - p, s = q2 - q;
  const double d1 = cross(r, q - p), d2 = cross(r, q2 - p);
  const double d3 = cross(s, p - q), d4 = cross(s, p2 - q);
  return ((d1 <= 0.0 && d2 >= 0.0) || (d1 >= 0.0 && d2 <= 0.0)) &&
         ((d3 <= 0.0 && d4 >= 0.0) || (d3 >= 0.0 && d4 <= 0.0));
}

double point_segment_distance(const Vec2& p, const Vec2& a, const Vec2& b) {
  const Vec2 ab = b - a;
  const double len2 = ab.squaredNorm();
  const double t = len2 > 0.0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
  return (p - (a + t * ab)).norm();
}

/// The least distance between two outlines that do not overlap (0 when they do).
double outline_distance(const Polygon2& a, const Polygon2& b) {
  if (outlines_overlap(a, b)) return 0.0;
  double d = std::numeric_limits<double>::infinity();
  for (int pass = 0; pass < 2; ++pass) {
    const Polygon2& p = pass == 0 ? a : b;
    const Polygon2& q = pass == 0 ? b : a;
    for (const Vec2& v : p)
      for (std::size_t j = 0; j < q.size(); ++j)
        d = std::min(d, point_segment_distance(v, q[j], q[(j + 1) % q.size()]));
  }
  return d;
}

/// How far the item's outline reaches from its frame's origin.
double reach_m(const FoodItem& item) {
  double r = 0.0;
  for (const Vec2& p : item.outline_m) r = std::max(r, p.norm());
  return r;
}

/// Whether two items lie at least `clearance_m` apart: their reach first,
/// the outlines only when those overlap.
bool clear_of(const FoodItem& a, const FoodItem& b, double clearance_m) {
  if ((a.at_m - b.at_m).norm() > reach_m(a) + reach_m(b) + clearance_m) return true;
  return outline_distance(belt_outline(a), belt_outline(b)) >= clearance_m;
}

/// Whether the outline lies inside the frame with `margin_m` to spare.
bool inside_frame(const Polygon2& outline_m, const CameraView& view, double margin_m) {
  const double margin_px = margin_m * view.px_per_m;
  for (const Vec2& p : outline_m) {
    const Vec2 px = belt_to_image(view, p);
    if (px.x() < margin_px || px.y() < margin_px || px.x() > view.cols - 1 - margin_px ||
        px.y() > view.rows - 1 - margin_px)
      return false;
  }
  return true;
}

}  // namespace

void validate(const FoodSceneSpec& s) {
  if (s.products < 0 || s.products > 64)
    throw InvalidInput("a scene holds 0 to 64 products", "/products");
  if (!(s.touching_share >= 0.0 && s.touching_share <= 1.0))
    throw InvalidInput("touching_share must be 0 to 1", "/touching_share");
  if (!(s.touch_overlap_min_m >= 0.0 && s.touch_overlap_min_m <= s.touch_overlap_max_m &&
        s.touch_overlap_max_m <= 0.01))
    throw InvalidInput("the touching overlap must satisfy 0 <= min <= max <= 10 mm",
                       "/touch_overlap_m");
  if (!(s.clearance_m >= 0.0 && s.clearance_m <= 0.1))
    throw InvalidInput("the clearance must be 0 to 100 mm", "/clearance_m");
}

bool outlines_overlap(const Polygon2& a, const Polygon2& b) {
  if (a.size() < 3 || b.size() < 3) return false;
  for (std::size_t i = 0; i < a.size(); ++i)
    for (std::size_t j = 0; j < b.size(); ++j)
      if (segments_cross(a[i], a[(i + 1) % a.size()], b[j], b[(j + 1) % b.size()])) return true;
  // No edges cross: one inside the other, or apart.
  return contains(a, b.front()) || contains(b, a.front());
}

void place_touching(const FoodItem& a, FoodItem& b, const Vec2& direction, double overlap_m) {
  if (!(std::abs(direction.norm() - 1.0) < 1e-6))
    throw InvalidInput("the touching direction must be a unit vector");
  if (!(overlap_m >= 0.0)) throw InvalidInput("the touching overlap must not be negative");
  const Polygon2 fixed = belt_outline(a);
  // Far enough apart to be clear: both outlines' reach from their origins.
  double apart = reach_m(a) + reach_m(b) + 0.001, together = 0.0;
  const auto overlaps_at = [&](double d) {
    b.at_m = a.at_m + d * direction;
    return outlines_overlap(fixed, belt_outline(b));
  };
  // Bisection to 10 µm: the farthest distance at which the outlines meet.
  while (apart - together > 1e-5) {
    const double mid = 0.5 * (apart + together);
    (overlaps_at(mid) ? together : apart) = mid;
  }
  b.at_m = a.at_m + std::max(0.0, together - overlap_m) * direction;
}

FoodScene make_food_scene(const FoodSceneSpec& spec, const CameraView& view, std::mt19937_64& rng) {
  validate(spec);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  const int pairs = std::min(
      spec.products / 2, static_cast<int>(std::lround(spec.touching_share * spec.products / 2.0)));
  const double cols_m = view.cols / view.px_per_m, rows_m = view.rows / view.px_per_m;
  FoodScene scene;
  const auto fits = [&](const std::vector<FoodItem>& group) {
    for (const FoodItem& item : group) {
      if (!inside_frame(belt_outline(item), view, spec.clearance_m)) return false;
      for (const FoodItem& other : scene.items)
        if (!clear_of(item, other, spec.clearance_m)) return false;
    }
    return true;
  };
  // Each group (a pair, then the singles) gets a bounded number of tries at
  // a fresh position; a product drawn once keeps its size and shape.
  constexpr int kTries = 400;
  for (int g = 0; g < pairs + (spec.products - 2 * pairs); ++g) {
    const bool pair = g < pairs;
    std::vector<FoodItem> group{make_food_item(spec.product, spec.spread, rng)};
    if (pair) group.push_back(make_food_item(spec.product, spec.spread, rng));
    const double overlap_m = spec.touch_overlap_min_m +
                             (spec.touch_overlap_max_m - spec.touch_overlap_min_m) * uniform(rng);
    bool placed = false;
    for (int t = 0; t < kTries && !placed; ++t) {
      group[0].at_m = view.origin_m + Vec2(cols_m * uniform(rng), rows_m * uniform(rng));
      group[0].angle_rad = 2.0 * M_PI * uniform(rng);
      if (pair) {
        group[1].angle_rad = 2.0 * M_PI * uniform(rng);
        const double heading = 2.0 * M_PI * uniform(rng);
        place_touching(group[0], group[1], {std::cos(heading), std::sin(heading)}, overlap_m);
      }
      placed = fits(group);
    }
    if (!placed)
      throw InvalidInput("the scene's products do not fit the camera's frame; use fewer",
                         "/products");
    if (pair)
      scene.touching.emplace_back(static_cast<int>(scene.items.size()),
                                  static_cast<int>(scene.items.size()) + 1);
    for (FoodItem& item : group) scene.items.push_back(std::move(item));
  }
  return scene;
}

}  // namespace pickcell::sim::food

#pragma once
// The truth under a rendered food frame, against what the vision measured:
// each item's own outline in pixels, its inertia vector measured the same way
// (what the batch takes as the true vector and adds its error budget to), and
// the errors of the product the vision found nearest to it.

#include <cmath>
#include <optional>
#include <vector>

#include "pickcell/core/food/product_finder.hpp"
#include "pickcell/drivers/sim/food/food_image.hpp"

namespace pickcell::sim::food::test {

using pickcell::food::FoundProduct;
using pickcell::food::PlanarVector;

/// The signed difference a − b brought into (−π, π].
inline double signed_angle(double a, double b) {
  double d = std::remainder(a - b, 2.0 * M_PI);
  if (d <= -M_PI) d += 2.0 * M_PI;
  return d;
}

/// The item's true inertia vector in image pixels.
inline PlanarVector truth_px(const FoodItem& item, const CameraView& view) {
  Polygon2 px;
  for (const Vec2& p : belt_outline(item)) px.push_back(belt_to_image(view, p));
  return pickcell::food::inertia_vector(px);
}

/// One product's errors against its truth.
struct VisionError {
  Vec2 centroid_m = Vec2::Zero();  ///< measured − true, on the belt plane
  /// measured − true axis, in (−π/2, π/2]: the axis, whatever its direction.
  double axis_rad = 0.0;
  bool flipped = false;  ///< the direction is the other way round
  const FoundProduct* found = nullptr;
};

/// The product found nearest to the item's true centroid, and its errors;
/// nothing when none lies within `max_px`.
inline std::optional<VisionError> error_of(const FoodItem& item, const CameraView& view,
                                           const std::vector<FoundProduct>& found, double max_px) {
  const PlanarVector truth = truth_px(item, view);
  const FoundProduct* nearest = nullptr;
  for (const FoundProduct& p : found)
    if (!nearest || (p.inertia_px.origin - truth.origin).norm() <
                        (nearest->inertia_px.origin - truth.origin).norm())
      nearest = &p;
  if (!nearest || (nearest->inertia_px.origin - truth.origin).norm() > max_px) return std::nullopt;
  VisionError e;
  e.found = nearest;
  e.centroid_m = (nearest->inertia_px.origin - truth.origin) / view.px_per_m;
  const double d = signed_angle(nearest->inertia_px.angle_rad, truth.angle_rad);
  e.flipped = std::abs(d) > 0.5 * M_PI;
  e.axis_rad = e.flipped ? signed_angle(d, M_PI) : d;
  return e;
}

}  // namespace pickcell::sim::food::test

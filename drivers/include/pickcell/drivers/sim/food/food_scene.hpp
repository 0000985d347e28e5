#pragma once
// A camera frame's worth of products on the belt (the food issue, §2: random
// positions and orientations, and sometimes touching), for render_food_image.
//
// Products lie apart with a clearance, except a share of them that lie in
// touching pairs: soft products pushed together on the belt flatten where they
// meet, so seen from above their outlines overlap by a few millimetres along
// the line of their centres. Without that overlap two convex products would
// meet at a point, and the binary image would keep them apart anyway; with it
// they are one region, which is what the vision has to split.

#include <cstdint>
#include <random>
#include <utility>
#include <vector>

#include "pickcell/drivers/sim/food/food_image.hpp"
#include "pickcell/drivers/sim/food/food_item.hpp"

namespace pickcell::sim::food {

/// What a scene holds (a scene's fields; a recipe may set them).
struct FoodSceneSpec {
  FoodProduct product = FoodProduct::kBurger;
  FoodSpread spread;
  int products = 5;
  /// The share of the products that lie touching a neighbour, in pairs
  /// (0 to 1; round(share × products / 2) pairs).
  double touching_share = 0.0;
  /// How far a touching pair's outlines overlap along their centres' line,
  /// drawn uniformly in [min, max]: the flattening of the pressed edges.
  double touch_overlap_min_m = 0.001;
  double touch_overlap_max_m = 0.003;
  /// The least gap between products that do not touch, and to the frame's edge.
  double clearance_m = 0.008;
};

/// Throws InvalidInput naming the first bad field.
void validate(const FoodSceneSpec& spec);

struct FoodScene {
  std::vector<FoodItem> items;
  /// The touching pairs, as indices into `items`.
  std::vector<std::pair<int, int>> touching;
};

/// A seeded scene inside the camera's view: every product whole in the frame,
/// at a random orientation. Throws InvalidInput when the products do not fit
/// the frame (after a bounded number of tries).
FoodScene make_food_scene(const FoodSceneSpec& spec, const CameraView& view, std::mt19937_64& rng);

/// Moves `b` along `direction` (a unit vector) from `a`'s centre until their
/// outlines touch, then back towards `a` by `overlap_m`. Throws InvalidInput
/// for a direction that is not a unit vector or a negative overlap.
void place_touching(const FoodItem& a, FoodItem& b, const Vec2& direction, double overlap_m);

/// Whether two closed outlines (belt plane) overlap or touch.
bool outlines_overlap(const Polygon2& a, const Polygon2& b);

}  // namespace pickcell::sim::food

#pragma once
// Grey images of food products on the belt, from how light reaches the
// camera (the food paper's Figs. 3-5):
//  - a light table: the illumination beneath shines through the belt and is
//    absorbed by the product along its thickness (Beer-Lambert), so the
//    product is dark on bright, its thin rounded edge lighter: high contrast;
//  - fluorescent ambient light on a light belt: the lamps' falloff makes a
//    gradient across the frame, and the product's lower, textured
//    reflectance and its shaded rounded edge set it apart: lower contrast.
// Seeded sensor noise (read and shot) on both.

#include <cstdint>
#include <opencv2/core.hpp>
#include <string_view>
#include <vector>

#include "pickcell/drivers/sim/food/food_item.hpp"

namespace pickcell::sim::food {

enum class Lighting { kLightTable, kFluorescentBelt };

std::string_view to_string(Lighting lighting);
/// "light_table" or "fluorescent"; throws InvalidInput naming them.
Lighting lighting_from_string(std::string_view name);

/// The camera over the belt: image x along the belt's x, image y along its y.
struct CameraView {
  int cols = 640;
  int rows = 480;
  double px_per_m = 1500.0;
  Vec2 origin_m = Vec2::Zero();  ///< the belt point at pixel (0, 0)
};

/// A belt point's pixel, and back.
Vec2 belt_to_image(const CameraView& view, const Vec2& belt_m);
Vec2 image_to_belt(const CameraView& view, const Vec2& image_px);

/// Renders the items (later ones over earlier ones) as an 8-bit grey frame.
cv::Mat render_food_image(const std::vector<FoodItem>& items, Lighting lighting,
                          const CameraView& view, std::uint64_t seed);

}  // namespace pickcell::sim::food

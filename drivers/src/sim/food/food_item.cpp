#include "pickcell/drivers/sim/food/food_item.hpp"

#include <algorithm>
#include <array>
#include <cmath>

namespace pickcell::sim::food {

FoodItem make_exact_item(FoodProduct product, const FoodDims& dims) {
  FoodItem item;
  item.product = product;
  item.dims = dims;
  item.outline_m = pickcell::food::product_outline(product, dims, 240);
  item.surface_friction.fill(1.0);
  item.mass_kg = pickcell::food::polygon_area(item.outline_m) * item.thickness_m * 1050.0;
  return item;
}

FoodItem make_food_item(FoodProduct product, const FoodSpread& spread, std::mt19937_64& rng) {
  std::normal_distribution<double> unit(0.0, 1.0);
  const auto factor = [&] { return 1.0 + spread.size_sd * std::clamp(unit(rng), -4.0, 4.0); };
  FoodDims dims = pickcell::food::standard_dims(product);
  dims.length_m *= (1.0 + spread.offset.length_m) * factor();
  dims.width_m *= (1.0 + spread.offset.width_m) * factor();
  if (product == FoodProduct::kTrapezoid)
    dims.narrow_m =
        std::min(dims.narrow_m * (1.0 + spread.offset.narrow_m) * factor(), 0.9 * dims.width_m);
  FoodItem item = make_exact_item(product, dims);
  item.thickness_m = spread.thickness_m * factor();
  item.texture_seed = rng();

  // Irregular edges: the outline moved along the radius from its centre by a
  // few low harmonics (lumps of a minced or cut edge) and a finer jitter.
  if (spread.edge_roughness_m > 0.0) {
    std::uniform_real_distribution<double> phase(0.0, 2.0 * M_PI);
    // Orders 3 to 9, each as its amplitude and its phase's unit vector.
    constexpr int kFirstOrder = 3, kLastOrder = 9;
    struct Harmonic {
      double amplitude_m;
      double cos_phase, sin_phase;
    };
    std::array<Harmonic, kLastOrder - kFirstOrder + 1> harmonics;
    for (int h = kFirstOrder; h <= kLastOrder; ++h) {
      const double amplitude_m = spread.edge_roughness_m * unit(rng) / std::sqrt(h - 2.0);
      const double phi = phase(rng);
      harmonics[h - kFirstOrder] = {amplitude_m, std::cos(phi), std::sin(phi)};
    }
    for (Vec2& p : item.outline_m) {
      const double r = p.norm();
      if (r < 1e-9) continue;
      double dr = 0.25 * spread.edge_roughness_m * std::clamp(unit(rng), -3.0, 3.0);
      // Σ a_h·cos(h·θ + φ_h) over the point's direction θ, with cos and sin
      // of h·θ by turning (cos θ, sin θ) = p / r on: 7 cos and an atan2 a
      // point had been a sixth of the food sim's time.
      const double c1 = p.x() / r, s1 = p.y() / r;
      double c = c1, s = s1;         // of h·θ, from h = 1
      const auto next_order = [&] {  // h·θ to (h + 1)·θ
        const double next_c = c * c1 - s * s1;
        s = s * c1 + c * s1;
        c = next_c;
      };
      for (int h = 1; h < kFirstOrder; ++h) next_order();
      for (const Harmonic& h : harmonics) {
        dr += h.amplitude_m * (c * h.cos_phase - s * h.sin_phase);
        next_order();
      }
      p *= std::max(0.5, (r + dr) / r);
    }
  }
  // Drawn after the outline, so a product's size and edge are those of the
  // same seed before the surface and the belt were modelled.
  for (double& f : item.surface_friction)
    f = std::exp(spread.friction_log_sd * std::clamp(unit(rng), -4.0, 4.0));
  item.belt_friction = std::max(
      0.05, spread.belt_friction + spread.belt_friction_sd * std::clamp(unit(rng), -3.0, 3.0));
  item.mass_kg =
      pickcell::food::polygon_area(item.outline_m) * item.thickness_m * spread.density_kg_per_m3;
  return item;
}

double FoodItem::friction_factor_at(const Vec2& belt_point_m) const {
  const Vec2 d = belt_point_m - at_m;
  const double own = std::atan2(d.y(), d.x()) - angle_rad;
  const double turns = own / (2.0 * M_PI);
  const double frac = turns - std::floor(turns);
  const auto n = surface_friction.size();
  return surface_friction[std::min(n - 1, static_cast<std::size_t>(frac * n))];
}

Polygon2 belt_outline(const FoodItem& item) {
  const double c = std::cos(item.angle_rad), s = std::sin(item.angle_rad);
  Polygon2 out;
  out.reserve(item.outline_m.size());
  for (const Vec2& p : item.outline_m)
    out.emplace_back(item.at_m.x() + c * p.x() - s * p.y(), item.at_m.y() + s * p.x() + c * p.y());
  return out;
}

}  // namespace pickcell::sim::food

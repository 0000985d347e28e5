#include "pickcell/core/food/grasp_vector.hpp"

#include <array>
#include <cmath>
#include <limits>

#include "pickcell/core/errors.hpp"
#include "pickcell/core/food/food_product.hpp"
#include "pickcell/core/plane_vectors.hpp"

namespace pickcell::food {
namespace {

/// The three fingers' reach from `centre` (infinite when a ray misses).
std::array<double, 3> reaches(const Polygon2& outline, const Vec2& centre, double angle_rad) {
  std::array<double, 3> r{};
  for (int k = 0; k < 3; ++k) {
    const auto d = ray_exit(outline, centre, unit_at(angle_rad + k * 2.0 * M_PI / 3.0));
    r[k] = d ? *d : std::numeric_limits<double>::infinity();
  }
  return r;
}

}  // namespace

std::optional<RayHit> ray_hit(const Polygon2& outline, const Vec2& origin, const Vec2& direction) {
  std::optional<RayHit> best;
  for (std::size_t i = 0, n = outline.size(); i < n; ++i) {
    const Vec2& a = outline[i];
    const Vec2 edge = outline[(i + 1) % n] - a;
    const double denom = cross(direction, edge);
    if (std::abs(denom) < 1e-15) continue;  // parallel
    const Vec2 to_a = a - origin;
    const double t = cross(to_a, edge) / denom;
    const double u = cross(to_a, direction) / denom;
    if (t > 1e-12 && u >= 0.0 && u <= 1.0 && (!best || t < best->distance)) best = RayHit{t, i};
  }
  return best;
}

std::optional<double> ray_exit(const Polygon2& outline, const Vec2& origin, const Vec2& direction) {
  const auto hit = ray_hit(outline, origin, direction);
  return hit ? std::optional<double>(hit->distance) : std::nullopt;
}

ProductGrasp offline_grasp(const Polygon2& outline, double finger_angle_rad) {
  const PlanarVector inertia = inertia_vector(outline);
  const double angle = inertia.angle_rad + finger_angle_rad;
  // Newton on the two differences of reach, from the centre of mass, with a
  // numeric Jacobian: the reaches are smooth inside a convex-ish outline.
  const auto residual = [&](const Vec2& c) {
    const auto r = reaches(outline, c, angle);
    return Vec2(r[0] - r[1], r[1] - r[2]);
  };
  Vec2 c = inertia.origin;
  Vec2 f = residual(c);
  const double scale = std::sqrt(polygon_area(outline));
  for (int iteration = 0; iteration < 50 && f.allFinite() && f.norm() > 1e-9 * scale; ++iteration) {
    const double h = 1e-6 * scale;
    Eigen::Matrix2d J;
    J.col(0) = (residual(c + Vec2(h, 0)) - f) / h;
    J.col(1) = (residual(c + Vec2(0, h)) - f) / h;
    if (!J.allFinite() || std::abs(J.determinant()) < 1e-18) break;
    Vec2 step = -J.partialPivLu().solve(f);
    // Damped: halve the step until the residual falls.
    for (int halving = 0; halving < 20; ++halving, step *= 0.5) {
      const Vec2 g = residual(c + step);
      if (g.allFinite() && g.norm() < f.norm()) {
        c += step;
        f = g;
        break;
      }
    }
  }
  if (!f.allFinite() || f.norm() > 1e-6 * scale || !contains(outline, c))
    throw InvalidInput("no grasp centre reaches the outline at one radius from all three fingers");
  ProductGrasp grasp;
  const Vec2 offset = c - inertia.origin;
  const Vec2 along = inertia.direction();
  grasp.deviation_m = {offset.dot(along), cross(along, offset)};
  grasp.finger_angle_rad = finger_angle_rad;
  grasp.ring_radius_m = reaches(outline, c, angle)[0];
  return grasp;
}

PlanarVector online_grasp(const PlanarVector& inertia, const ProductGrasp& grasp,
                          double units_per_m) {
  const Vec2 along = inertia.direction();
  const Vec2 across(-along.y(), along.x());
  PlanarVector g;
  g.origin = inertia.origin +
             units_per_m * (grasp.deviation_m.x() * along + grasp.deviation_m.y() * across);
  g.angle_rad = wrap_angle(inertia.angle_rad + grasp.finger_angle_rad);
  return g;
}

}  // namespace pickcell::food

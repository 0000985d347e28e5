#include "pickcell/core/food/grasp_deformation.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>

#include "pickcell/core/errors.hpp"
#include "pickcell/core/plane_vectors.hpp"

namespace pickcell::food {
namespace {

void require(bool ok, const char* field, const std::string& message) {
  if (!ok) throw InvalidInput(std::string(field) + " " + message, field);
}

/// The outline's inward normal at a point on edge `edge`, from the chord
/// across ±`half_window_m` of outline around it: a measured contour's pixel
/// steps do not make the normal jump, and a model's corner is rounded as a
/// fingertip of that size would feel it.
Vec2 inward_normal(const Polygon2& outline, std::size_t edge, const Vec2& at, const Vec2& inside,
                   double half_window_m) {
  const std::size_t n = outline.size();
  // Walk forward from the edge's end and backward from its start.
  Vec2 ahead = outline[(edge + 1) % n];
  double run = (ahead - at).norm();
  for (std::size_t i = edge + 1; run < half_window_m && i < edge + n; ++i) {
    const Vec2 next = outline[(i + 1) % n];
    run += (next - ahead).norm();
    ahead = next;
  }
  Vec2 behind = outline[edge];
  run = (at - behind).norm();
  for (std::size_t i = edge + n; run < half_window_m && i > edge + 1; --i) {
    const Vec2 prev = outline[(i - 1) % n];
    run += (behind - prev).norm();
    behind = prev;
  }
  Vec2 tangent = ahead - behind;
  if (tangent.norm() < 1e-15) tangent = outline[(edge + 1) % n] - outline[edge];
  Vec2 normal(-tangent.y(), tangent.x());
  normal.normalize();
  return normal.dot(inside - at) >= 0.0 ? normal : -normal;
}

/// The common closed radius where the indentations' resistance balances the
/// drive: Σ k (r_k − r_c)⁺ = F.
double closed_radius(std::array<double, 3> reach, double k, double drive_n) {
  std::sort(reach.begin(), reach.end(), std::greater<>());
  double sum = 0.0;
  for (int touching = 1; touching <= 3; ++touching) {
    sum += reach[touching - 1];
    const double r = (sum - drive_n / k) / touching;
    if (touching == 3 || r >= reach[touching]) return r;
  }
  return reach[2];
}

// The fingertip is a rubber pad about 10 mm wide: pressed into the product
// it conforms to the edge under it and pushes along the mean of the normals
// it covers, so a rough edge's lumps smaller than the pad (a cut fillet's
// fibres, a crumb) do not turn the contact, while a curve or a corner
// larger than it does. (A 1.5 mm window felt every pixel step and lump as a
// turn of the contact normal.)
constexpr double kHalfWindow_m = 0.005;

}  // namespace

ProductMechanics standard_mechanics(FoodProduct product) {
  ProductMechanics m;
  switch (product) {
    case FoodProduct::kBurger:
      m.contact_stiffness_n_per_m = 2600.0;  // minced and pressed: firm
      m.vulnerability_n = 15.0;
      break;
    case FoodProduct::kTrapezoid:
    case FoodProduct::kFillet:
      m.contact_stiffness_n_per_m = 1500.0;  // fish flakes under the fingers
      m.vulnerability_n = 8.0;
      break;
    case FoodProduct::kChickenBreast:
      m.contact_stiffness_n_per_m = 2000.0;
      m.vulnerability_n = 12.0;
      break;
  }
  return m;
}

ThreeFingerGripper standard_gripper(const ProductGrasp& standard_grasp) {
  ThreeFingerGripper g;
  g.ring_radius_m = standard_grasp.ring_radius_m;
  return g;
}

void validate(const ThreeFingerGripper& g) {
  require(g.ring_radius_m >= 0.005 && g.ring_radius_m <= 0.3, "/gripper/ring_radius_m",
          "must be 0.005 to 0.3");
  require(g.ring_inner_tol_m >= 0.0 && g.ring_inner_tol_m < g.ring_radius_m,
          "/gripper/ring_inner_tol_m", "must be 0 to below the ring radius");
  require(g.ring_outer_tol_m >= 0.0 && g.ring_outer_tol_m <= 0.3, "/gripper/ring_outer_tol_m",
          "must be 0 to 0.3");
  require(g.friction > 0.0 && g.friction <= 3.0, "/gripper/friction", "must be above 0, at most 3");
  require(g.drive_force_n > 0.0 && g.drive_force_n <= 1000.0, "/gripper/drive_force_n",
          "must be above 0, at most 1000");
  require(g.finger_speed_m_per_s > 0.0 && g.finger_speed_m_per_s <= 5.0,
          "/gripper/finger_speed_m_per_s", "must be above 0, at most 5");
  require(g.finger_mass_kg > 0.0 && g.finger_mass_kg <= 5.0, "/gripper/finger_mass_kg",
          "must be above 0, at most 5");
  require(g.finger_bending_n_per_rad > 0.0 && g.finger_bending_n_per_rad <= 1e6,
          "/gripper/finger_bending_n_per_rad", "must be above 0, at most 1e6");
}

void validate(const ProductMechanics& m) {
  require(m.contact_stiffness_n_per_m >= 10.0 && m.contact_stiffness_n_per_m <= 1e6,
          "/product/contact_stiffness_n_per_m", "must be 10 to 1e6");
  require(m.vulnerability_n > 0.0 && m.vulnerability_n <= 1e4, "/product/vulnerability_n",
          "must be above 0, at most 1e4");
}

GraspDeformation simulate_grasp(const Polygon2& outline, const PlanarVector& grasp,
                                const ThreeFingerGripper& g, const ProductMechanics& m) {
  GraspDeformation out;
  const Vec2 c = grasp.origin;
  const double k = m.contact_stiffness_n_per_m;
  std::array<double, 3> reach{};
  std::array<Vec2, 3> axis{};
  for (int i = 0; i < 3; ++i) {
    FingerContact& f = out.fingers[i];
    axis[i] = unit_at(grasp.angle_rad + i * 2.0 * M_PI / 3.0);
    const auto hit = ray_hit(outline, c, axis[i]);
    if (!hit) {
      out.infeasible = "finger " + std::to_string(i + 1) + " meets no edge";
      return out;
    }
    f.reach_m = hit->distance;
    f.point = c + hit->distance * axis[i];
    f.normal_in = inward_normal(outline, hit->edge, f.point, c, kHalfWindow_m);
    reach[i] = hit->distance;
  }
  out.closed_radius_m = closed_radius(reach, k, g.drive_force_n);
  const double cone = std::atan(g.friction);
  const Vec2 centre_of_mass = inertia_vector(outline).origin;
  for (int i = 0; i < 3; ++i) {
    FingerContact& f = out.fingers[i];
    const Vec2 push = -axis[i];
    f.dtheta_c_rad = std::atan2(cross(f.normal_in, push), f.normal_in.dot(push));
    f.steady_force_n = k * std::max(0.0, f.reach_m - out.closed_radius_m);
    f.touches = f.steady_force_n > 0.0;
    f.initial_force_n = f.touches ? g.finger_speed_m_per_s * std::sqrt(k * g.finger_mass_kg) : 0.0;
    f.d_r_m = f.reach_m - g.ring_radius_m;
    f.in_ring = f.d_r_m >= -g.ring_inner_tol_m && f.d_r_m <= g.ring_outer_tol_m;
    f.in_cone = std::abs(f.dtheta_c_rad) <= cone;
    // Sticking: along the finger. Sliding: on the cone's edge nearest it, the
    // finger bent sideways by the part of its push the surface cannot take.
    Vec2 direction = push;
    if (!f.in_cone) {
      const double edge = std::copysign(cone, f.dtheta_c_rad);
      direction = Eigen::Rotation2Dd(edge) * f.normal_in;
      const double off_axis = std::abs(f.dtheta_c_rad) - cone;
      f.dtheta_f_rad = std::copysign(
          f.steady_force_n * std::sin(off_axis) / g.finger_bending_n_per_rad, f.dtheta_c_rad);
    }
    const Vec2 force = f.steady_force_n * direction;
    out.force_n += force;
    out.moment_nm += cross(f.point - centre_of_mass, force);
    out.risk_index =
        std::max(out.risk_index, std::max(f.initial_force_n, f.steady_force_n) / m.vulnerability_n);
  }
  for (int i = 0; i < 3 && out.infeasible.empty(); ++i) {
    const FingerContact& f = out.fingers[i];
    const std::string which = "finger " + std::to_string(i + 1);
    if (!f.touches)
      out.infeasible = which + " does not touch the product";
    else if (!f.in_ring)
      out.infeasible = which + " lands outside the grasp ring";
    else if (!f.in_cone)
      out.infeasible = which + " leaves the friction cone";
  }
  out.feasible = out.infeasible.empty();
  return out;
}

}  // namespace pickcell::food

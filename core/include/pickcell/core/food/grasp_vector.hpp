#pragma once
// The grasp vector of the three-finger gripper (the food paper, "A vector
// approach to manipulation").
//
// Off-line, from the product model: the inertia vector V_I^T of the standard
// outline, the grasp vector V_g^T, and the deviation V_d^T = V_I^T − V_g^T.
// The gripper's three fingers sit at 120° and close together, so V_g^T is the
// centre from which the three fingers, closing along their rays, reach the
// outline at the same radius: all three touch at once and none pushes the
// product before the others. Their contacts make the equilateral triangle of
// the paper's Fig. 11 (d-e-g); V_g points at the first finger's contact. Which
// way the first finger points, relative to V_I, is the model's choice.
//
// On-line: V_g^C = V_I^C − V_d (eq. 1). The paper calls V_d invariant; we read
// that as fixed in the product's own frame, so the measured orientation
// rotates it: V_g^C's origin is V_I^C's origin plus R(θ_I^C) d, where d is the
// deviation expressed along V_I^T, and V_g^C's angle is θ_I^C plus the model's
// finger angle. (A V_d fixed in the camera frame would put the fingers off the
// product as soon as it turns.)

#include <optional>

#include "pickcell/core/food/inertia_vector.hpp"

namespace pickcell::food {

/// What the off-line stage keeps of a product model for the on-line grasp.
struct ProductGrasp {
  /// From V_I's origin to V_g's, in V_I's frame (x along V_I), metres.
  Vec2 deviation_m = Vec2::Zero();
  /// V_g's angle minus V_I's.
  double finger_angle_rad = 0.0;
  /// The distance from the grasp centre to each contact: the grasp ring r0.
  double ring_radius_m = 0.0;
};

/// Where a ray first meets a polygon's edge: the distance along the ray and
/// the edge (from vertex `edge` to the next).
struct RayHit {
  double distance = 0.0;
  std::size_t edge = 0;
};

/// Where a ray from `origin` along the unit `direction` first meets the
/// polygon's edge (from inside: where it leaves), or nothing when it meets none.
std::optional<RayHit> ray_hit(const Polygon2& outline, const Vec2& origin, const Vec2& direction);

/// ray_hit's distance alone.
std::optional<double> ray_exit(const Polygon2& outline, const Vec2& origin, const Vec2& direction);

/// The off-line grasp: the centre where the three rays at `finger_angle_rad`
/// from V_I (and 120°, 240° beyond) reach the outline at one radius. Throws
/// InvalidInput when no such centre lies inside the outline.
ProductGrasp offline_grasp(const Polygon2& standard_outline_m, double finger_angle_rad);

/// Eq. 1 on-line: the grasp vector from the measured inertia vector, in the
/// inertia vector's units, which are `units_per_m` to the metre (pixels per
/// metre for an image, 1 on the belt plane).
PlanarVector online_grasp(const PlanarVector& inertia, const ProductGrasp& grasp,
                          double units_per_m);

}  // namespace pickcell::food

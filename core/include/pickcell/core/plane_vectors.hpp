#pragma once
// Two operations on plane vectors that the food planners and the food sim share.

#include <cmath>

#include "pickcell/core/geometry.hpp"

namespace pickcell {

/// The z component of a × b: positive when b turns counter-clockwise from a.
inline double cross(const Vec2& a, const Vec2& b) { return a.x() * b.y() - a.y() * b.x(); }

/// The unit vector at `angle_rad` counter-clockwise from +x.
inline Vec2 unit_at(double angle_rad) { return {std::cos(angle_rad), std::sin(angle_rad)}; }

}  // namespace pickcell

#pragma once
// Numbers in the JSON the server sends. Private to server/.

#include <cmath>
#include <nlohmann/json.hpp>

#include "pickcell/core/geometry.hpp"

namespace pickcell::server {

/// A finite number, or null: JSON has no NaN or infinity.
inline nlohmann::json number(double v) { return std::isfinite(v) ? nlohmann::json(v) : nullptr; }

/// A plane point as [x, y], each a number().
inline nlohmann::json xy(const Vec2& v) {
  return nlohmann::json::array({number(v.x()), number(v.y())});
}

}  // namespace pickcell::server

#pragma once
// Test helpers: small deterministic clouds with known geometry.

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <functional>
#include <random>

#include "pickcell/core/point_cloud.hpp"

namespace pickcell::test {

/// Points on a regular grid over [-hx, hx] × [-hy, hy] with height z(x, y).
inline Points grid_cloud(double hx, double hy, double step,
                         const std::function<double(double, double)>& z) {
  // Integer indices, so that the grid is symmetric about the origin.
  const auto nx = static_cast<int>(std::lround(hx / step));
  const auto ny = static_cast<int>(std::lround(hy / step));
  Points points;
  for (int i = -nx; i <= nx; ++i) {
    for (int j = -ny; j <= ny; ++j) {
      const double x = i * step;
      const double y = j * step;
      points.emplace_back(static_cast<float>(x), static_cast<float>(y),
                          static_cast<float>(z(x, y)));
    }
  }
  return points;
}

inline Points transformed(const Points& points, const Eigen::Isometry3d& X) {
  Points out;
  out.reserve(points.size());
  for (const auto& p : points) out.push_back((X * p.cast<double>()).cast<float>());
  return out;
}

inline Points shuffled(Points points, unsigned seed) {
  std::mt19937 rng(seed);
  std::shuffle(points.begin(), points.end(), rng);
  return points;
}

}  // namespace pickcell::test

#include "pickcell/core/geometry.hpp"

#include <algorithm>
#include <cmath>

namespace pickcell {

double signed_area(const Polygon2& polygon) {
  double twice_area = 0.0;
  const std::size_t n = polygon.size();
  for (std::size_t i = 0; i < n; ++i) {
    const Vec2& a = polygon[i];
    const Vec2& b = polygon[(i + 1) % n];
    twice_area += a.x() * b.y() - b.x() * a.y();
  }
  return 0.5 * twice_area;
}

bool contains(const Polygon2& polygon, const Vec2& point) {
  bool inside = false;
  const std::size_t n = polygon.size();
  for (std::size_t i = 0, j = n - 1; i < n; j = i++) {
    const Vec2& a = polygon[i];
    const Vec2& b = polygon[j];
    if ((a.y() > point.y()) != (b.y() > point.y())) {
      const double x_cross = a.x() + (point.y() - a.y()) * (b.x() - a.x()) / (b.y() - a.y());
      if (point.x() < x_cross) inside = !inside;
    }
  }
  return inside;
}

double perimeter(const Polygon2& polygon) {
  double length = 0.0;
  for (std::size_t i = 0; i < polygon.size(); ++i) {
    length += (polygon[(i + 1) % polygon.size()] - polygon[i]).norm();
  }
  return length;
}

Polygon2 resample(const Polygon2& input, double spacing_m) {
  // Start at the vertex of largest x: a canonical start that moves with the
  // polygon's frame, so two outlines of the same shape are sampled alike.
  Polygon2 polygon = input;
  if (!polygon.empty()) {
    const auto start = std::max_element(polygon.begin(), polygon.end(),
                                        [](const Vec2& a, const Vec2& b) { return a.x() < b.x(); });
    std::rotate(polygon.begin(), start, polygon.end());
  }
  const double total = perimeter(polygon);
  if (polygon.size() < 2 || total <= 0.0 || spacing_m <= 0.0) return polygon;
  const auto count = static_cast<std::size_t>(std::max(3.0, std::round(total / spacing_m)));
  const double step = total / static_cast<double>(count);

  Polygon2 out;
  out.reserve(count);
  std::size_t edge = 0;
  double edge_start = 0.0;  // arc length at the start of `edge`
  for (std::size_t k = 0; k < count; ++k) {
    const double s = step * static_cast<double>(k);
    double edge_length = (polygon[(edge + 1) % polygon.size()] - polygon[edge]).norm();
    while (edge_start + edge_length < s && edge + 1 < polygon.size()) {
      edge_start += edge_length;
      ++edge;
      edge_length = (polygon[(edge + 1) % polygon.size()] - polygon[edge]).norm();
    }
    const double t = edge_length > 0.0 ? std::clamp((s - edge_start) / edge_length, 0.0, 1.0) : 0.0;
    out.push_back(polygon[edge] + t * (polygon[(edge + 1) % polygon.size()] - polygon[edge]));
  }
  return out;
}

double polygon_iou(const Polygon2& a, const Polygon2& b, double cell_m) {
  if (a.size() < 3 || b.size() < 3) return 0.0;
  Eigen::AlignedBox2d box;
  for (const Vec2& p : a) box.extend(p);
  for (const Vec2& p : b) box.extend(p);
  const auto nx = static_cast<int>(std::ceil(box.sizes().x() / cell_m)) + 1;
  const auto ny = static_cast<int>(std::ceil(box.sizes().y() / cell_m)) + 1;
  long both = 0;
  long either = 0;
  for (int iy = 0; iy < ny; ++iy) {
    for (int ix = 0; ix < nx; ++ix) {
      const Vec2 p = box.min() + Vec2((ix + 0.5) * cell_m, (iy + 0.5) * cell_m);
      const bool in_a = contains(a, p);
      const bool in_b = contains(b, p);
      both += (in_a && in_b) ? 1 : 0;
      either += (in_a || in_b) ? 1 : 0;
    }
  }
  return either > 0 ? static_cast<double>(both) / static_cast<double>(either) : 0.0;
}

Pose rotated_about_local_y(const Pose& X, double angle_rad) {
  return X * Eigen::AngleAxisd(angle_rad, Vec3::UnitY());
}

Pose translated_along_local_z(const Pose& X, double distance_m) {
  return X * Eigen::Translation3d(0.0, 0.0, distance_m);
}

}  // namespace pickcell

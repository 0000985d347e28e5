#include "pickcell/core/food/inertia_vector.hpp"

#include <cmath>
#include <vector>

#include "pickcell/core/errors.hpp"

namespace pickcell::food {

Vec2 PlanarVector::direction() const { return {std::cos(angle_rad), std::sin(angle_rad)}; }

double wrap_angle(double angle_rad) {
  const double two_pi = 2.0 * M_PI;
  double a = std::fmod(angle_rad, two_pi);
  if (a < 0.0) a += two_pi;
  return a >= two_pi ? 0.0 : a;
}

PlanarVector inertia_vector(const cv::Moments& signed_moments) {
  if (!(std::abs(signed_moments.m00) > 1e-18)) throw InvalidInput("the shape has no area");
  // A polygon wound clockwise has moments of the other sign: all flip together.
  const double k = signed_moments.m00 > 0.0 ? 1.0 : -1.0;
  cv::Moments m = signed_moments;
  for (double* x :
       {&m.m00, &m.m10, &m.m01, &m.mu20, &m.mu11, &m.mu02, &m.mu30, &m.mu21, &m.mu12, &m.mu03})
    *x *= k;
  PlanarVector v;
  v.origin = {m.m10 / m.m00, m.m01 / m.m00};
  // The axis of minimum second moment (the principal axis of the larger
  // eigenvalue of the covariance).
  const double axis = 0.5 * std::atan2(2.0 * m.mu11, m.mu20 - m.mu02);
  const double c = std::cos(axis), s = std::sin(axis);
  // The third central moment of the shape projected on the axis: its sign
  // says on which side the mass reaches farther.
  const double third =
      c * c * c * m.mu30 + 3.0 * c * c * s * m.mu21 + 3.0 * c * s * s * m.mu12 + s * s * s * m.mu03;
  v.angle_rad = wrap_angle(third < 0.0 ? axis + M_PI : axis);
  return v;
}

PlanarVector inertia_vector(const Polygon2& outline) {
  std::vector<cv::Point2f> points;
  points.reserve(outline.size());
  for (const Vec2& p : outline)
    points.emplace_back(static_cast<float>(p.x()), static_cast<float>(p.y()));
  if (points.size() < 3) throw InvalidInput("an outline needs at least three points");
  return inertia_vector(cv::moments(points));
}

}  // namespace pickcell::food

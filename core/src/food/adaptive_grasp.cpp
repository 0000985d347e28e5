#include "pickcell/core/food/adaptive_grasp.hpp"

#include <Eigen/Dense>
#include <array>
#include <cmath>
#include <limits>

#include "pickcell/core/errors.hpp"

namespace pickcell::food {

void validate(const AdaptiveSearch& s) {
  if (!(s.centre_range_m >= 0.0 && s.centre_range_m <= 0.02))
    throw InvalidInput("the adaptive grasp's centre range must be 0 to 0.02 m",
                       "/food/adaptive/centre_range_m");
  if (!(s.angle_range_rad >= 0.0 && s.angle_range_rad <= 0.35))
    throw InvalidInput("the adaptive grasp's angle range must be 0 to 0.35 rad",
                       "/food/adaptive/angle_range_rad");
}

double weighed_imbalance_n(const GraspDeformation& g, double radius_m) {
  const double turn_n = g.moment_nm / radius_m;
  return std::sqrt(g.force_n.squaredNorm() + turn_n * turn_n);
}

AdaptiveGrasp adaptive_grasp(const Polygon2& outline, const PlanarVector& fixed,
                             const ThreeFingerGripper& gripper, const ProductMechanics& mechanics,
                             const AdaptiveSearch& search) {
  validate(search);
  const double radius_m = std::sqrt(polygon_area(outline) / M_PI);
  AdaptiveGrasp out;
  // A point of the search: (x, y) offset of the centre, θ offset of the angle.
  struct Point {
    Eigen::Vector3d at = Eigen::Vector3d::Zero();
    GraspDeformation grasp;
    double cost = std::numeric_limits<double>::infinity();
  };
  const auto in_range = [&](const Eigen::Vector3d& at) {
    return std::abs(at.x()) <= search.centre_range_m + 1e-12 &&
           std::abs(at.y()) <= search.centre_range_m + 1e-12 &&
           std::abs(at.z()) <= search.angle_range_rad + 1e-12;
  };
  const auto grasp_at = [&](const Eigen::Vector3d& at) {
    return PlanarVector{fixed.origin + at.head<2>(), wrap_angle(fixed.angle_rad + at.z())};
  };
  const auto evaluate = [&](const Eigen::Vector3d& at) {
    Point p;
    p.at = at;
    p.grasp = simulate_grasp(outline, grasp_at(at), gripper, mechanics);
    ++out.evaluations;
    if (p.grasp.feasible) p.cost = weighed_imbalance_n(p.grasp, radius_m);
    return p;
  };
  const Point start = evaluate(Eigen::Vector3d::Zero());
  Point best = start;
  out.fixed_imbalance_n =
      start.grasp.feasible ? start.cost : weighed_imbalance_n(start.grasp, radius_m);

  // The compass search: the six neighbours at the current steps; move to the
  // best that improves, or halve the steps. An infeasible start moves to the
  // first feasible neighbour found (its cost is finite, the start's is not).
  double step_c = 0.001, step_a = M_PI / 180.0;
  const double min_c = step_c / 32.0;  // the angle's step halves with the centre's
  if (search.centre_range_m > 0.0 || search.angle_range_rad > 0.0) {
    while (step_c >= min_c && out.evaluations < 200) {
      Point next = best;
      for (int axis = 0; axis < 3; ++axis) {
        const double step = axis < 2 ? step_c : step_a;
        for (const double sign : {1.0, -1.0}) {
          Eigen::Vector3d at = best.at;
          at[axis] += sign * step;
          if (!in_range(at)) continue;
          const Point p = evaluate(at);
          if (p.cost < next.cost) next = p;
        }
      }
      if (next.cost < best.cost) {
        best = next;
      } else {
        step_c *= 0.5;
        step_a *= 0.5;
      }
    }
    // The force is nearly linear in the centre's offset: one Newton step on
    // it, from a finite-difference Jacobian, often lands well inside the
    // compass's last step.
    if (std::isfinite(best.cost)) {
      const double h = min_c;
      const Point px = evaluate(best.at + Eigen::Vector3d(h, 0.0, 0.0));
      const Point py = evaluate(best.at + Eigen::Vector3d(0.0, h, 0.0));
      Eigen::Matrix2d J;
      J.col(0) = (px.grasp.force_n - best.grasp.force_n) / h;
      J.col(1) = (py.grasp.force_n - best.grasp.force_n) / h;
      if (J.allFinite() && std::abs(J.determinant()) > 1e-9) {
        const Vec2 step = -J.partialPivLu().solve(best.grasp.force_n);
        Eigen::Vector3d at = best.at;
        at.head<2>() += step;
        if (in_range(at)) {
          const Point p = evaluate(at);
          if (p.cost < best.cost) best = p;
        }
      }
    }
  }
  out.grasp = grasp_at(best.at);
  out.offset_m = best.at.head<2>();
  out.turn_rad = best.at.z();
  out.deformation = best.grasp;
  out.imbalance_n = weighed_imbalance_n(best.grasp, radius_m);
  return out;
}

}  // namespace pickcell::food

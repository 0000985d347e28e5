#include "pickcell/drivers/sim/pcb/belt_drag.hpp"

#include <cmath>
#include <numbers>

#include "pickcell/drivers/sim/gravity.hpp"

namespace pickcell::sim::pcb {

namespace {

Vec2 rotate(const Vec2& v, double a) {
  const double c = std::cos(a), s = std::sin(a);
  return Vec2(c * v.x() - s * v.y(), s * v.x() + c * v.y());
}
}  // namespace

Vec2 BoardPose::to_base(const Vec2& board_xy) const { return xy_m + rotate(board_xy, yaw_rad); }
Vec2 BoardPose::to_board(const Vec2& base_xy) const { return rotate(base_xy - xy_m, -yaw_rad); }

double press_force_n(const ChamberSeal& seal, const DragModel& drag) {
  if (!seal.touching) return 0.0;
  return drag.press_force_n + drag.absorber_stiffness_n_per_m * std::max(0.0, seal.rise_m);
}

double suction_force_n(const std::array<double, 4>& p, const SmartCupModel& cup) {
  const double quarter = 0.25 * std::numbers::pi * cup.lip_radius_m * cup.lip_radius_m;
  return quarter * (p[0] + p[1] + p[2] + p[3]);
}

BoardPose drag_step(const BoardPose& pose, const PcbBoard& board, const ChamberSeal& seal,
                    const Vec2& cup_xy_m, const Vec2& cup_velocity, const Vec2& belt_velocity,
                    double dt_s, const DragModel& drag, const SmartCupModel& cup) {
  BoardPose next = pose;
  const Vec2 rel = belt_velocity - cup_velocity;  // belt relative to the cup
  const double push = press_force_n(seal, drag);
  if (push <= 0.0 || rel.norm() < 1e-6) {
    next.xy_m += belt_velocity * dt_s;  // nothing holds it: it rides the belt
    return next;
  }
  const double grip = drag.cup_board_friction * (push + suction_force_n(seal.vacuum_pa, cup));
  const double pull = drag.belt_board_friction * (board.mass_kg * kGravity_m_per_s2 + push);
  if (grip < pull) {
    next.xy_m += belt_velocity * dt_s;  // the board rides on, the cup slides over it
    return next;
  }
  // Held: the board moves with the cup, the belt slides under it. The belt's
  // drag acts at the centroid; its torque about the cup turns the board if it
  // beats the cup's torsional grip (a disc of friction, 2/3 r).
  next.xy_m += cup_velocity * dt_s;
  const Vec2 arm = pose.to_base(board.centroid_m()) - cup_xy_m;
  const Vec2 dir = rel.normalized();
  const double torque = pull * (arm.x() * dir.y() - arm.y() * dir.x());
  const double resist = grip * (2.0 / 3.0) * cup.lip_radius_m;
  const double lever = arm.norm();
  if (std::abs(torque) > resist && lever > 1e-4) {
    // The centroid is carried sideways at the belt's speed, reduced by the
    // share of the torque the cup resists.
    const double excess = 1.0 - resist / std::abs(torque);
    const double sideways = std::abs(arm.x() * dir.y() - arm.y() * dir.x()) / lever;
    const double omega = std::copysign(excess * rel.norm() * sideways / lever, torque);
    const double dth = omega * dt_s;
    next.yaw_rad += dth;
    next.xy_m = cup_xy_m + rotate(next.xy_m - cup_xy_m, dth);
  }
  return next;
}

}  // namespace pickcell::sim::pcb

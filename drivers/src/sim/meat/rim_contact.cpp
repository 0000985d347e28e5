#include "pickcell/drivers/sim/meat/rim_contact.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace pickcell::sim {

bool cup_may_touch(const MeatPiece& piece, const Pose& X_base_tool, const Vec3& rim_center_base,
                   const SuctionCupSpec& cup) {
  const double reach = 0.5 * std::max(cup.major_axis_m, cup.minor_axis_m);
  const double tilt_sin =
      std::sqrt(std::max(0.0, 1.0 - std::pow(X_base_tool.rotation().col(2).z(), 2)));
  return !(rim_center_base.z() - reach * tilt_sin > piece.top_bound_z);
}

RimContact sample_rim(const MeatPiece& piece, const Pose& X_base_tool, const Vec2& center_tool,
                      const Vec3& rim_center_base, const SuctionCupSpec& cup) {
  RimContact contact;
  contact.profile.edge_drop_m = piece.shape.thickness_m;
  double compression = -1.0;
  for (int k = 0; k < kRimSamples; ++k) {
    const double t = 2.0 * std::numbers::pi * k / kRimSamples;
    const Vec2 r = center_tool +
                   Vec2(0.5 * cup.minor_axis_m * std::cos(t), 0.5 * cup.major_axis_m * std::sin(t));
    const Vec3 rim_base = X_base_tool * Vec3(r.x(), r.y(), 0.0);
    bool meat = false;
    const double h = piece.height_at(rim_base.head<2>(), &meat);
    contact.profile.on_meat[k] = meat;
    contact.profile.points[k] = Vec3(r.x(), r.y(), h);
    compression = std::max(compression, h - rim_base.z());
  }
  contact.compression_m = std::max(
      compression, piece.height_at(rim_center_base.head<2>(), nullptr) - rim_center_base.z());
  return contact;
}

double contact_force_n(double compression_m, const GripperSpec& gripper, const SimHardware& hw) {
  double force = std::min(hw.bellows_stiffness_n_per_m * compression_m, gripper.piston.force_n());
  if (compression_m > gripper.cup.bellows_stroke_m + gripper.piston.stroke_m)
    force *= 4.0;  // bottomed out
  return force;
}

}  // namespace pickcell::sim

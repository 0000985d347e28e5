#include "pickcell/drivers/sim/meat/transfer_loads.hpp"

#include <algorithm>
#include <limits>

namespace pickcell::sim {

TransferLoads transfer_loads(const HangingLoad& load, const Vec3& acceleration_m_per_s2,
                             int holding, const SimHardware& hw) {
  TransferLoads out;
  out.vertical_n = load.mass_kg * (kGravity_m_per_s2 + acceleration_m_per_s2.z());
  const double horizontal = acceleration_m_per_s2.head<2>().norm();
  out.swing_n = hw.swing_factor * load.floppiness * load.mass_kg * horizontal;
  out.per_cup_n = (out.vertical_n + out.swing_n) / holding;
  return out;
}

std::array<double, kCupCount> swing_shares(const MeatPiece& piece, const Pose& X_base_tool,
                                           const GripperSpec& gripper) {
  const auto centers = gripper.cup_centers_tool();
  std::size_t low = 0;
  std::size_t high = 0;
  for (std::size_t i = 1; i < kCupCount; ++i) {
    if (centers[i].x() < centers[low].x()) low = i;
    if (centers[i].x() > centers[high].x()) high = i;
  }
  const double half_rim = 0.5 * gripper.cup.minor_axis_m;  // the minor axis lies along the rod
  const double low_edge = centers[low].x() - half_rim;
  const double high_edge = centers[high].x() + half_rim;

  // The piece's area on a 5 mm grid of its own frame, seen from the tool.
  constexpr double kStep_m = 0.005;
  Vec2 lo = Vec2::Constant(std::numeric_limits<double>::infinity());
  Vec2 hi = -lo;
  for (const Vec2& v : piece.shape.outline) {
    lo = lo.cwiseMin(v);
    hi = hi.cwiseMax(v);
  }
  const Pose X_tool_piece = X_base_tool.inverse() * piece.X_base_piece;
  std::array<double, kCupCount> overhang{};
  for (double x = lo.x(); x <= hi.x(); x += kStep_m) {
    for (double y = lo.y(); y <= hi.y(); y += kStep_m) {
      if (!piece.shape.inside(Vec2(x, y))) continue;
      const double x_tool = (X_tool_piece * Vec3(x, y, 0.0)).x();
      if (x_tool < low_edge) overhang[low] += 1.0;
      if (x_tool > high_edge) overhang[high] += 1.0;
    }
  }
  const double total = overhang[low] + (low == high ? 0.0 : overhang[high]);
  std::array<double, kCupCount> shares{};
  for (std::size_t i = 0; i < kCupCount; ++i)
    shares[i] = total > 0.0 ? overhang[i] / total : 1.0 / kCupCount;
  return shares;
}

}  // namespace pickcell::sim

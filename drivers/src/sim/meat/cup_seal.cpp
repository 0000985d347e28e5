#include "pickcell/drivers/sim/meat/cup_seal.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <numbers>

namespace pickcell::sim {

double lip_compliance_m(double contact_force_n, double vacuum_pa, const SimHardware& hw) {
  return hw.lip_compliance_m + hw.lip_compliance_per_n * contact_force_n +
         hw.lip_compliance_per_pa * vacuum_pa;
}

double rim_segment_m(const SuctionCupSpec& cup) {
  return std::numbers::pi * 0.25 * (cup.major_axis_m + cup.minor_axis_m) * 2.0 / kRimSamples;
}

double channel_leak_m2(const std::array<double, kRimSamples>& deviation_m, double compliance_m,
                       double rim_segment_m, const SimHardware& hw) {
  double leak = hw.micro_leak_m2;
  for (const double deviation : deviation_m) {
    const double excess = deviation - compliance_m;
    if (excess > 0.0) leak += 0.5 * excess * rim_segment_m;  // a triangular channel under the lip
  }
  return std::min(leak, hw.open_leak_m2);
}

SealLeak seal_leak(const RimProfile& rim, double compliance_m, double rim_segment_m,
                   const SimHardware& hw) {
  // The bellows tilt to the least-squares plane of the surface under the rim.
  Eigen::Matrix3d normal = Eigen::Matrix3d::Zero();
  Vec3 rhs = Vec3::Zero();
  int meat_points = 0;
  for (int k = 0; k < kRimSamples; ++k) {
    if (!rim.on_meat[k]) continue;
    const Vec3 row(1.0, rim.points[k].x(), rim.points[k].y());
    normal += row * row.transpose();
    rhs += row * rim.points[k].z();
    ++meat_points;
  }
  Vec3 plane = Vec3::Zero();
  if (meat_points >= 3) plane = normal.ldlt().solve(rhs);
  SealLeak seal;
  for (int k = 0; k < kRimSamples; ++k) {
    const double fit = plane.x() + plane.y() * rim.points[k].x() + plane.z() * rim.points[k].y();
    // Off the meat, the lip hangs over the piece's edge: the gap is the drop to what is below.
    seal.deviation_m[k] =
        rim.on_meat[k] && meat_points >= 3 ? std::abs(rim.points[k].z() - fit) : rim.edge_drop_m;
    seal.worst_excess_m = std::max(seal.worst_excess_m, seal.deviation_m[k] - compliance_m);
  }
  seal.leak_m2 = channel_leak_m2(seal.deviation_m, compliance_m, rim_segment_m, hw);
  return seal;
}

}  // namespace pickcell::sim

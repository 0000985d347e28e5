#include "pickcell/drivers/sim/meat/transfer_loads.hpp"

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

}  // namespace pickcell::sim

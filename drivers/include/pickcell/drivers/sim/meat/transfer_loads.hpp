#pragma once
// The loads on the cups while the piece hangs from them on the way to the belt:
// its weight under the vertical acceleration, and the swing of the overhanging
// sheet under the horizontal one.

#include "pickcell/core/geometry.hpp"
#include "pickcell/drivers/sim/meat/sim_hardware.hpp"

namespace pickcell::sim {

/// What hangs from the cups.
struct HangingLoad {
  double mass_kg = 0.0;     ///< the piece and whatever came along with it
  double floppiness = 0.5;  ///< share of it that overhangs and swings
};

/// The loads of one tick of the transfer.
struct TransferLoads {
  double per_cup_n = 0.0;   ///< on each gripping cup
  double vertical_n = 0.0;  ///< what a payload sensor reads (× g)
  double swing_n = 0.0;
};

TransferLoads transfer_loads(const HangingLoad& load, const Vec3& acceleration_m_per_s2,
                             int holding, const SimHardware& hw);

}  // namespace pickcell::sim

#include "pickcell/drivers/sim/meat/cup_strength.hpp"

#include <numbers>

namespace pickcell::sim {

double cup_pull_off_n(double vacuum_pa, const SuctionCupSpec& cup, const SimHardware& hw) {
  const double area_eff =
      hw.effective_area_fraction * std::numbers::pi * 0.25 * cup.major_axis_m * cup.minor_axis_m;
  return vacuum_pa * area_eff * hw.meat_peel_factor;
}

}  // namespace pickcell::sim

#include "pickcell/drivers/sim/meat/lift_loads.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace pickcell::sim {

double reference_piston_force_n() { return 1.15e5 * std::numbers::pi * 0.25 * 0.032 * 0.032; }

double pocket_sealed_fraction(double underside_seal, double squeeze_ratio) {
  return std::min(0.95, underside_seal * std::pow(std::max(squeeze_ratio, 0.0), 0.7));
}

double pocket_suction_pa(double sealed_fraction, double separation_speed_m_per_s,
                         const SimHardware& hw) {
  const double v = separation_speed_m_per_s;
  return hw.pocket_max_suction_pa * sealed_fraction * v / (v + hw.pocket_half_speed_m_per_s);
}

LiftLoads lift_loads(std::array<LiftStrip, kCupCount>& strips, const LiftPiece& piece,
                     double tilt_rad, int holding, const SimHardware& hw) {
  LiftLoads out;
  const double strip_area = piece.area_m2 / kCupCount;
  double lifted_fraction = 0.0;
  for (std::size_t i = 0; i < kCupCount; ++i) {
    LiftStrip& strip = strips[i];
    const bool neighbour_vented =
        (i > 0 && strips[i - 1].vented) || (i + 1 < kCupCount && strips[i + 1].vented);
    const double vent_rise =
        hw.pocket_vent_rise_m * (neighbour_vented ? hw.neighbour_vent_factor : 1.0);
    lifted_fraction += std::clamp(strip.rise_m / hw.pocket_vent_rise_m, 0.0, 1.0) / kCupCount;
    if (strip.vented || strip.rise_m <= 0.0) continue;
    if (strip.rise_m >= vent_rise) {
      strip.vented = true;
      continue;
    }
    // How enclosed this strip's pocket is: a strip beside a vented one, or an
    // end strip peeled up by tilting, lets air in from that side.
    double enclosure = neighbour_vented ? hw.neighbour_vent_factor : 1.0;
    if (i != 1) enclosure *= std::max(0.0, 1.0 - tilt_rad / hw.tilt_vent_rad);
    out.pocket_n[i] = enclosure *
                      pocket_suction_pa(piece.pocket_sealed, strip.rise_speed_m_per_s, hw) *
                      strip_area;
    out.pocket_total_n += out.pocket_n[i];
  }
  out.lifted_weight_n = piece.mass_kg * kGravity_m_per_s2 * lifted_fraction;
  const double peel = piece.floppiness * hw.peel_share * out.lifted_weight_n;
  for (std::size_t i = 0; i < kCupCount; ++i) {
    if (!strips[i].gripping) continue;
    out.cup_load_n[i] = (out.lifted_weight_n + peel) / holding + out.pocket_n[i];
  }
  return out;
}

double hold_down_n(const MeatPiece* below, int pressed_by, double separation_speed_m_per_s,
                   const SimHardware& hw) {
  if (below == nullptr) return kBoxMass_kg * kGravity_m_per_s2;
  const double pressed =
      1.0 + hw.pressed_seal_gain * std::max(1.0, static_cast<double>(pressed_by));
  const double below_sealed = std::min(0.95, below->underside_seal * pressed);
  return below->mass_kg * kGravity_m_per_s2 +
         pocket_suction_pa(below_sealed, separation_speed_m_per_s, hw) * below->area_m2;
}

}  // namespace pickcell::sim

#include "pickcell/drivers/sim/meat/ejector.hpp"

#include <algorithm>
#include <cmath>

namespace pickcell::sim {
namespace {

constexpr double kBlowOffRate_pa_per_s = 2000e3;  // positive pressure vents the cup in ~40 ms

double supply_flow(const CupLine& line, const SimHardware& hw) {
  return line.supply_on ? hw.ejector_free_flow_m3_per_s : 0.0;
}

double leak_coefficient(const CupLine& line, const SimHardware& hw) {
  const double backflow = line.valve && !line.supply_on ? hw.ejector_backflow_m2 : 0.0;
  return hw.orifice_discharge * (line.leak_m2 + backflow) *
         std::sqrt(2.0 / hw.air_density_kg_per_m3);
}

}  // namespace

double ejector_flow_m3_per_s(double vacuum_pa, const CupLine& line, const SimHardware& hw) {
  return line.valve
             ? supply_flow(line, hw) * std::max(0.0, 1.0 - vacuum_pa / hw.ejector_max_vacuum_pa)
             : 0.0;
}

double leak_flow_m3_per_s(double vacuum_pa, const CupLine& line, const SimHardware& hw) {
  return leak_coefficient(line, hw) * std::sqrt(std::max(0.0, vacuum_pa));
}

double next_vacuum_pa(double vacuum_pa, const CupLine& line, const SimHardware& hw, double dt_s) {
  if (line.blowing) return std::max(0.0, vacuum_pa - kBlowOffRate_pa_per_s * dt_s);
  const double gain = hw.atmosphere_pa / hw.cup_volume_m3 * dt_s;
  const double supply = supply_flow(line, hw);
  const double leak_coeff = leak_coefficient(line, hw);
  // Solve p' = p + gain * (ejector(p') - leak(p')) for p' by bisection; the
  // right side falls as p' rises, so there is one root.
  auto residual = [&](double p_next) {
    const double ejector =
        line.valve ? supply * std::max(0.0, 1.0 - p_next / hw.ejector_max_vacuum_pa) : 0.0;
    const double leak = leak_coeff * std::sqrt(std::max(0.0, p_next));
    return p_next - vacuum_pa - gain * (ejector - leak);
  };
  double lo = 0.0;
  double hi = std::max(vacuum_pa, hw.ejector_max_vacuum_pa);
  if (residual(lo) >= 0.0) return 0.0;
  for (int iteration = 0; iteration < 26; ++iteration) {  // to 1e-3 Pa
    const double mid = 0.5 * (lo + hi);
    (residual(mid) > 0.0 ? hi : lo) = mid;
  }
  return 0.5 * (lo + hi);
}

double equilibrium_vacuum_pa(const CupLine& line, const SimHardware& hw) {
  // Ejector flow falls and leak flow rises with the level: one crossing, if any.
  if (ejector_flow_m3_per_s(0.0, line, hw) <= 0.0) return 0.0;
  double lo = 0.0;
  double hi = hw.ejector_max_vacuum_pa;
  for (int iteration = 0; iteration < 60; ++iteration) {
    const double mid = 0.5 * (lo + hi);
    (ejector_flow_m3_per_s(mid, line, hw) > leak_flow_m3_per_s(mid, line, hw) ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

}  // namespace pickcell::sim

#include "pickcell/core/pcb/chamber_direction.hpp"

#include <algorithm>

namespace pickcell::pcb {

ChamberVacuum chamber_vacuum(double atmosphere_pa, const ChamberVacuum& absolute_pa) {
  ChamberVacuum out{};
  for (std::size_t n = 0; n < out.size(); ++n) out[n] = atmosphere_pa - absolute_pa[n];
  return out;
}

double mean_vacuum_pa(const ChamberVacuum& p) { return 0.25 * (p[0] + p[1] + p[2] + p[3]); }

Vec2 haptic_direction_tool(const ChamberVacuum& p, double noise_threshold_pa) {
  const bool all_below =
      std::all_of(p.begin(), p.end(), [&](double v) { return v < noise_threshold_pa; });
  if (all_below) return Vec2::Zero();
  const Vec2 v((p[0] + p[3]) - (p[1] + p[2]), (p[2] + p[3]) - (p[0] + p[1]));
  const double norm = v.norm();
  // A balanced reading has no direction; a tiny norm would only amplify noise.
  if (!(norm > 1e-9)) return Vec2::Zero();
  return v / norm;
}

}  // namespace pickcell::pcb

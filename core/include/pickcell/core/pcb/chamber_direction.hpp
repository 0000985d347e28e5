#pragma once
// Eq. 1 of the PCB paper: the direction toward the chambers holding more vacuum.
//
//   chambers, looking down the tool's z axis (Fig. 3b):   3 | 4    +y
//                                                         --+--
//                                                         2 | 1    +x →

#include <array>

#include "pickcell/core/geometry.hpp"

namespace pickcell::pcb {

/// Vacuum per chamber (Pa below atmosphere), chamber N at index N-1.
using ChamberVacuum = std::array<double, 4>;

/// P_N = P_atm - P_Ch.N for sensors that read absolute pressure.
ChamberVacuum chamber_vacuum(double atmosphere_pa, const ChamberVacuum& absolute_pa);

/// Mean vacuum over the chambers.
double mean_vacuum_pa(const ChamberVacuum& vacuum_pa);

/// v = ((P1+P4) - (P2+P3)) x_tool + ((P3+P4) - (P1+P2)) y_tool, normalised, in
/// the tool frame. Zero when every chamber is below `noise_threshold_pa` (the
/// readings are noise), or when the chambers balance exactly.
Vec2 haptic_direction_tool(const ChamberVacuum& vacuum_pa, double noise_threshold_pa);

}  // namespace pickcell::pcb

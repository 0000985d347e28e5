#pragma once
// A cup line's vacuum: the venturi ejector's flow, which falls linearly to zero
// at its maximum vacuum, against the air that leaks in through the orifice
// under the lip (Q = Cd·A·sqrt(2p/ρ)), filling the cup's volume.

#include "pickcell/drivers/sim/meat/sim_hardware.hpp"

namespace pickcell::sim {

/// What a cup line sees this tick.
struct CupLine {
  bool valve = false;     ///< the ejector's valve is open
  bool supply_on = true;  ///< compressed air reaches the ejector
  bool blowing = false;   ///< positive pressure blows the cup off
  double leak_m2 = 0.0;   ///< orifice area under the lip
};

/// Ejector flow at a vacuum level (m³/s of free air); zero with the valve shut.
double ejector_flow_m3_per_s(double vacuum_pa, const CupLine& line, const SimHardware& hw);
/// Leak flow through the orifice at a vacuum level (m³/s), the ejector's
/// backflow included when its valve is open without supply air.
double leak_flow_m3_per_s(double vacuum_pa, const CupLine& line, const SimHardware& hw);

/// The vacuum after one time step: implicit in the level, because the leak
/// makes the equation stiff.
double next_vacuum_pa(double vacuum_pa, const CupLine& line, const SimHardware& hw, double dt_s);

/// The level at which ejector and leak flows balance (the line's steady state).
double equilibrium_vacuum_pa(const CupLine& line, const SimHardware& hw);

}  // namespace pickcell::sim

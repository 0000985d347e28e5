#pragma once
// Physical constants of the simulated meat cell's hardware: the ejectors, the
// cups and their lips, the air under the pieces, the sensors.

#include "pickcell/drivers/sim/gravity.hpp"

namespace pickcell::sim {

/// Physical constants of the simulated hardware.
struct SimHardware {
  double atmosphere_pa = 101325.0;
  double air_density_kg_per_m3 = 1.2;
  double orifice_discharge = 0.6;
  double ejector_max_vacuum_pa = 80e3;
  double ejector_free_flow_m3_per_s = 1.2e-3;  ///< 72 l/min of free air per cup
  double cup_volume_m3 = 0.5e-3;               ///< bellows and hose
  /// With its supply air gone, a venturi ejector without a non-return valve lets
  /// atmosphere back through its nozzle into an open cup line.
  double ejector_backflow_m2 = 1.5e-5;
  double micro_leak_m2 = 2e-7;  ///< a perfect seal still leaks a little
  double open_leak_m2 = 4e-4;   ///< cup off the surface
  double bellows_stiffness_n_per_m = 3000.0;
  double lip_compliance_m = 0.0034;       ///< ridge height the lip follows unloaded
  double lip_compliance_per_n = 3.3e-5;   ///< more under contact force (3 mm at 92 N)
  double lip_compliance_per_pa = 3.3e-8;  ///< and as vacuum draws the meat in (2 mm at 60 kPa)
  double effective_area_fraction = 0.8;
  double meat_peel_factor = 0.35;           ///< soft meat peels before it slides
  double pocket_max_suction_pa = 5.0e3;     ///< air-tight pocket at fast separation
  double pocket_half_speed_m_per_s = 0.05;  ///< separation speed for half of it
  double pocket_vent_rise_m = 0.015;        ///< rise at which a strip has vented
  double neighbour_vent_factor = 0.4;       ///< vents sooner beside a vented strip
  double tilt_vent_rad = 0.35;              ///< tilt that vents a strip from its edge
  double swing_factor = 20.0;               ///< dynamic peel of the swinging sheet
  /// Peel at the cup edges from the sheet hanging beside and between the cups,
  /// as a share of the lifted weight (times the product's floppiness).
  double peel_share = 0.3;
  /// How much sealing each piece that lay on a lower piece adds to its pocket.
  double pressed_seal_gain = 1.0;
  /// The box floor has drain ribs and is never pressed flat by pieces on it: a
  /// piece's underside seals only this share against it of what it seals
  /// against another piece, so the pocket to the floor leaks.
  double box_floor_seal_share = 0.45;
  /// How far the swinging sheet's peel lifts a lip at its edge, per newton of
  /// swing load on the cup (1.5 mm at 100 N): a cup sealed with little to
  /// spare opens a channel there.
  double lip_peel_per_n = 1.5e-5;
  double sensor_noise_pa = 250.0;
  double payload_noise_kg = 0.03;
  /// A cup whose vacuum reaches this has drawn the meat onto its lip and
  /// carries it from then on. A level of the physics only: not the cycle's
  /// attach wait (CycleSettings::hold_threshold_pa) nor a recipe's H1.
  double seated_vacuum_pa = 5e3;
  double lift_complete_m = 0.05;  ///< hanging free this high: the lift is done
};

}  // namespace pickcell::sim

#pragma once
// The smart-cup regrasp's numbers, one struct: the future `smart_cup` recipe
// section. Every default is the PCB paper's (section II.B, III.D); every field
// has a documented range that validate() enforces.

#include <cstdint>
#include <string_view>

namespace pickcell::pcb {

/// Where the board lies.
enum class Station { kTable, kBelt };

/// How the next grasp point is chosen after a failed attempt (eq. 2).
enum class JumpDirection {
  kHaptic,  ///< along eq. 1's direction from the chamber vacuum
  kRandom,  ///< along a seeded random unit vector (the paper's control)
};

std::string_view to_string(Station station);
std::string_view to_string(JumpDirection direction);

/// The regrasp parameters. Ranges are inclusive; JSON pointers in errors are
/// relative to the section ("/step_m").
struct SmartCupParams {
  Station station = Station::kTable;
  JumpDirection direction = JumpDirection::kHaptic;

  double atmosphere_pa = 101325.0;  ///< P_atm for absolute sensors [50 000, 120 000]
  /// Below this in every chamber the direction is zero (paper: 10 Pa table,
  /// 18 Pa belt) [0, 1000].
  double noise_threshold_pa = 10.0;
  double pause_s = 0.05;  ///< pause at the grasp height to read the chambers [0, 1]
  double lift_m = 0.015;  ///< ΔH, lift before the hold check [0.001, 0.1]
  double step_m = 0.005;  ///< ΔL, the jump [0.0005, 0.05]
  double hold_vacuum_pa =
      2000.0;                  ///< success: mean chamber vacuum above this, lifted [100, 90 000]
  double time_limit_s = 10.0;  ///< stop after this since the first approach [0.1, 120]
  /// The cup lip's height above the station surface at grasp: constant over
  /// attempts (paper fn. 3: flush with a flat board) [-0.01, 0.05].
  double grasp_height_m = 0.0011;

  // --- Adaptive step (the paper's future work, issue §5).
  bool adaptive_step = false;
  /// Two targets closer than this, two attempts apart, are an oscillation [0, 0.02].
  double oscillation_radius_m = 0.0015;
  /// The step is multiplied by this at the first oscillation [0.1, 1].
  double adaptive_step_scale = 0.5;
  /// Hovering (the cup held off the board by a tall part): mean vacuum at
  /// grasp below this [0, 2000].
  double hover_vacuum_pa = 200.0;
  /// The step is multiplied by this when hovering, to get off the part [1, 5].
  double hover_step_scale = 3.0;

  // --- Belt (section III.D).
  std::int32_t encoder_pulses_per_rev = 2000;  ///< [1, 1 000 000]
  double encoder_roller_diameter_m = 0.05;     ///< [0.005, 1]
  double workspace_start_m = 0.0;    ///< the start line along the belt axis (base y) [-5, 5]
  double workspace_length_m = 0.53;  ///< [0.05, 5]
  /// Move the cup with the belt while it pauses to read (issue §5), so the
  /// reading is of the spot it was taken for.
  bool track_belt_during_pause = false;
};

/// Throws InvalidInput naming the field by JSON pointer when one is out of range.
void validate(const SmartCupParams& params);

}  // namespace pickcell::pcb

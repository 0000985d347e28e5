#include "pickcell/core/pcb/smart_cup_params.hpp"

#include <cmath>
#include <string>

#include "pickcell/core/errors.hpp"

namespace pickcell::pcb {

std::string_view to_string(Station station) { return station == Station::kBelt ? "belt" : "table"; }

std::string_view to_string(JumpDirection direction) {
  return direction == JumpDirection::kRandom ? "random" : "haptic";
}

namespace {

void check(double value, double lo, double hi, const char* field) {
  // NaN fails both comparisons, so it is refused too.
  if (!(value >= lo && value <= hi))
    throw InvalidInput(std::string(field + 1) + " must be between " + std::to_string(lo) + " and " +
                           std::to_string(hi),
                       field);
}

}  // namespace

void validate(const SmartCupParams& p) {
  check(p.atmosphere_pa, 50000.0, 120000.0, "/atmosphere_pa");
  check(p.noise_threshold_pa, 0.0, 1000.0, "/noise_threshold_pa");
  check(p.pause_s, 0.0, 1.0, "/pause_s");
  check(p.lift_m, 0.001, 0.1, "/lift_m");
  check(p.step_m, 0.0005, 0.05, "/step_m");
  check(p.hold_vacuum_pa, 100.0, 90000.0, "/hold_vacuum_pa");
  check(p.time_limit_s, 0.1, 120.0, "/time_limit_s");
  check(p.grasp_height_m, -0.01, 0.05, "/grasp_height_m");
  check(p.oscillation_radius_m, 0.0, 0.02, "/oscillation_radius_m");
  check(p.adaptive_step_scale, 0.1, 1.0, "/adaptive_step_scale");
  check(p.hover_vacuum_pa, 0.0, 2000.0, "/hover_vacuum_pa");
  check(p.hover_step_scale, 1.0, 5.0, "/hover_step_scale");
  check(static_cast<double>(p.encoder_pulses_per_rev), 1.0, 1e6, "/encoder_pulses_per_rev");
  check(p.encoder_roller_diameter_m, 0.005, 1.0, "/encoder_roller_diameter_m");
  check(p.workspace_start_m, -5.0, 5.0, "/workspace_start_m");
  check(p.workspace_length_m, 0.05, 5.0, "/workspace_length_m");
}

}  // namespace pickcell::pcb

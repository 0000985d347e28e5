#pragma once
// The belt's travel from its encoder (PCB paper, section III.D): the belt axis
// is the robot's +y, and a target set at one encoder count moves with the belt
// by ΔD = d_{k+1} - d_k (eqs. 4-5).

#include <cstdint>

#include "pickcell/core/geometry.hpp"
#include "pickcell/core/pcb/smart_cup_params.hpp"

namespace pickcell::pcb {

class BeltTracker {
 public:
  /// Throws InvalidInput on a non-positive pulse count or roller diameter.
  BeltTracker(std::int32_t pulses_per_rev, double roller_diameter_m);
  explicit BeltTracker(const SmartCupParams& params)
      : BeltTracker(params.encoder_pulses_per_rev, params.encoder_roller_diameter_m) {}

  double metres_per_pulse() const { return metres_per_pulse_; }
  /// d, the belt's absolute travel at an encoder count.
  double travel_m(std::int64_t encoder_count) const;
  /// A point set on the belt at `from_count`, where it is at `to_count` (eq. 5).
  Vec2 carried(const Vec2& xy_m, std::int64_t from_count, std::int64_t to_count) const;

  /// The belt axis in the robot base frame.
  static Vec2 axis() { return Vec2(0.0, 1.0); }

 private:
  double metres_per_pulse_;
};

}  // namespace pickcell::pcb

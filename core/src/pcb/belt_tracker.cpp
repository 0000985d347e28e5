#include "pickcell/core/pcb/belt_tracker.hpp"

#include <numbers>

#include "pickcell/core/errors.hpp"

namespace pickcell::pcb {

BeltTracker::BeltTracker(std::int32_t pulses_per_rev, double roller_diameter_m) {
  if (pulses_per_rev <= 0) throw InvalidInput("encoder pulses per revolution must be positive");
  if (!(roller_diameter_m > 0.0)) throw InvalidInput("encoder roller diameter must be positive");
  metres_per_pulse_ = std::numbers::pi * roller_diameter_m / pulses_per_rev;
}

double BeltTracker::travel_m(std::int64_t encoder_count) const {
  return static_cast<double>(encoder_count) * metres_per_pulse_;
}

Vec2 BeltTracker::carried(const Vec2& xy_m, std::int64_t from_count, std::int64_t to_count) const {
  return xy_m + (travel_m(to_count) - travel_m(from_count)) * axis();
}

}  // namespace pickcell::pcb

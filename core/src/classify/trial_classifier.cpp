#include "pickcell/core/classify/trial_classifier.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <vector>

namespace pickcell {
namespace {

std::string kpa(double pa) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.1f kPa", pa / 1000.0);
  return buffer;
}

/// Confidence falls to 0.5 as a deciding value nears its threshold (within `band`).
double confidence_near(double value, double threshold, double band) {
  const double distance = std::abs(value - threshold);
  return distance >= band ? 1.0 : 0.5 + 0.5 * distance / band;
}

}  // namespace

Classification classify_trial(const TrialRecord& record, const SignalThresholds& thresholds) {
  Classification result;
  const auto attach = find_phase(record, Phase::kAttach);
  const auto lift = find_phase(record, Phase::kLift);
  const auto move = find_phase(record, Phase::kMove);
  const auto place = find_phase(record, Phase::kPlace);
  if (record.end != TrialEnd::kCompleted || !attach || !lift || !move || !place) {
    result.outcome = TrialOutcome::kAborted;
    result.reason = "the trial did not complete (" + std::string(to_string(record.end)) + ")";
    return result;
  }

  // FML: the payload while carried, against the planned piece's mass.
  std::vector<float> carried;
  for (const PayloadSample& p : record.payload) {
    if (p.t_s >= move->start_s && p.t_s <= move->end_s) carried.push_back(p.mass_kg);
  }
  if (!carried.empty() && record.expected_mass_kg > 0.0) {
    std::nth_element(carried.begin(), carried.begin() + carried.size() / 2, carried.end());
    const double median = carried[carried.size() / 2];
    const double limit = thresholds.double_lift_ratio * record.expected_mass_kg;
    if (median > limit) {
      result.outcome = TrialOutcome::kFML;
      result.phase = Phase::kMove;
      result.t_s = move->start_s;
      result.value = median;
      result.confidence = confidence_near(median, limit, 0.1 * limit);
      char text[160];
      std::snprintf(text, sizeof text,
                    "payload %.1f kg during the move, over %.2f x the planned %.1f kg", median,
                    thresholds.double_lift_ratio, record.expected_mass_kg);
      result.reason = text;
      return result;
    }
  }

  // Each cup's hold state with hysteresis, from the attach to the place.
  const double lost_below = thresholds.hold_pa - thresholds.hold_hysteresis_pa;
  std::array<bool, kCupCount> holding{};
  std::array<double, kCupCount> peak{};
  bool decided = false;
  for (const VacuumSample& s : record.vacuum) {
    if (decided || s.t_s < attach->start_s || s.t_s > place->end_s || s.cup >= kCupCount) continue;
    peak[s.cup] = std::max(peak[s.cup], static_cast<double>(s.vacuum_pa));
    if (!holding[s.cup] && s.vacuum_pa >= thresholds.hold_pa) holding[s.cup] = true;
    if (holding[s.cup] && s.vacuum_pa < lost_below) {
      const bool in_lift = s.t_s <= lift->end_s;
      result.outcome = in_lift ? TrialOutcome::kFL : TrialOutcome::kFM;
      result.cup = s.cup;
      result.phase = in_lift ? (s.t_s <= attach->end_s ? Phase::kAttach : Phase::kLift)
                             : (s.t_s <= move->end_s ? Phase::kMove : Phase::kPlace);
      result.t_s = s.t_s;
      result.value = s.vacuum_pa;
      // People read the reason: cups are numbered 1 to 3 there, as on the
      // console; `cup` stays the 0-based index.
      result.reason = "cup " + std::to_string(s.cup + 1) + " lost vacuum during the " +
                      std::string(to_string(*result.phase)) + ": " + kpa(s.vacuum_pa) + " below " +
                      kpa(lost_below);
      decided = true;
    }
    // A cup that has not reached H1 by the end of the lift never held.
    if (!decided && s.t_s > lift->end_s) {
      for (std::size_t c = 0; c < kCupCount; ++c) {
        if (holding[c]) continue;
        result.outcome = TrialOutcome::kFL;
        result.cup = static_cast<int>(c);
        result.phase = Phase::kLift;
        result.t_s = lift->end_s;
        result.value = peak[c];
        result.confidence =
            confidence_near(peak[c], thresholds.hold_pa, thresholds.hold_hysteresis_pa);
        result.reason = "cup " + std::to_string(c + 1) + " never reached the hold level: peak " +
                        kpa(peak[c]) + " below " + kpa(thresholds.hold_pa);
        decided = true;
        break;
      }
    }
  }
  if (decided) return result;
  result.outcome = TrialOutcome::kS;
  result.reason = "every cup held through the place";
  return result;
}

}  // namespace pickcell

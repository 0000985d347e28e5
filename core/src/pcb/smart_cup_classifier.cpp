#include "pickcell/core/pcb/smart_cup_classifier.hpp"

#include <algorithm>
#include <cstdio>
#include <numeric>
#include <optional>
#include <vector>

#include "pickcell/core/errors.hpp"

namespace pickcell::pcb {
namespace {

/// A raw board's parts per plan area, over and above its FR-4: the mean of
/// 2000 of the simulator's Level 2 boards (a plant weighs a sample of its own).
constexpr double kRawBoardPartsKgPerM2 = 0.395;

double mean(const std::array<float, 4>& pa) {
  return std::accumulate(pa.begin(), pa.end(), 0.0) / static_cast<double>(pa.size());
}

/// The median payload over the last kLiftPayloadWindowS of the lift of
/// `attempt`, if the trace has at least three samples there.
std::optional<double> lifted_payload_kg(const TrialRecord& record, int attempt, double& at_s) {
  const PhaseMarker* lift = nullptr;
  for (const PhaseMarker& m : record.phases)
    if (m.phase == Phase::kLift && m.attempt == attempt) lift = &m;
  if (!lift) return std::nullopt;
  std::vector<double> kg;
  for (const PayloadSample& p : record.payload)
    if (p.t_s >= lift->end_s - kLiftPayloadWindowS - 1e-9 && p.t_s <= lift->end_s + 1e-9)
      kg.push_back(p.mass_kg);
  if (kg.size() < 3) return std::nullopt;
  std::nth_element(kg.begin(), kg.begin() + kg.size() / 2, kg.end());
  at_s = lift->end_s;
  return kg[kg.size() / 2];
}

}  // namespace

double board_areal_density_kg_per_m2(ProductKind product) {
  constexpr double kFr4 = 0.0016 * 1850.0;
  if (product == ProductKind::kPcbBaseplate) return kFr4;
  if (product == ProductKind::kPcbRaw) return kFr4 + kRawBoardPartsKgPerM2;
  throw InvalidInput("product " + std::string(to_string(product)) + " is not a board", "/product");
}

Classification classify_smart_cup_trial(const TrialRecord& record, const SmartCupParams& params) {
  Classification verdict;
  if (record.end != TrialEnd::kCompleted || !record.smart_cup) {
    verdict.outcome = TrialOutcome::kAborted;
    verdict.reason = "the trial did not complete";
    return verdict;
  }
  const SmartCupTrial& cup = *record.smart_cup;
  const SmartCupAttempt* held = nullptr;
  for (const SmartCupAttempt& a : cup.attempts)
    if (a.held) held = &a;
  if (!held) {
    verdict.outcome = TrialOutcome::kFL;
    verdict.phase = Phase::kLift;
    verdict.t_s = cup.attempts.empty() ? record.end_s : cup.attempts.back().t_s;
    verdict.reason = std::to_string(cup.attempts.size()) + " attempts, none held";
    return verdict;
  }
  // Two boards came up: the payload at the top of the lift weighs more than one.
  // Only when the cup held the board the camera segmented (it may have
  // jumped onto another one): the expected mass is that board's.
  double lift_end_s = 0.0;
  const bool on_segmented_board =
      cup.board_outline_m.size() >= 3 && contains(cup.board_outline_m, held->cup_xy_at_capture_m);
  if (record.expected_mass_kg > 0.0 && on_segmented_board) {
    if (const auto kg = lifted_payload_kg(record, held->attempt, lift_end_s)) {
      const double limit = kTwoBoardsRatio * record.expected_mass_kg + kTwoBoardsMarginKg;
      if (*kg > limit) {
        verdict.outcome = TrialOutcome::kFML;
        verdict.phase = Phase::kLift;
        verdict.t_s = lift_end_s;
        verdict.value = *kg;
        char reason[160];
        std::snprintf(reason, sizeof reason,
                      "payload %.0f g at the top of the lift, over %.0f g for one board of "
                      "%.0f g",
                      1000.0 * *kg, 1000.0 * limit, 1000.0 * record.expected_mass_kg);
        verdict.reason = reason;
        return verdict;
      }
    }
  }
  // The carry: from the move's start to the place's end (the release follows).
  double from_s = 0.0, to_s = -1.0;
  for (const PhaseMarker& m : record.phases) {
    if (m.phase == Phase::kMove) from_s = m.start_s;
    if (m.phase == Phase::kMove || m.phase == Phase::kPlace) to_s = m.end_s;
  }
  // A seal just above the hold level reads below it now and then from the
  // sensor noise alone; only a fall past the noise floor is a drop (a dropped
  // board leaves the open cup, far below).
  const double dropped_below_pa = params.hold_vacuum_pa - params.noise_threshold_pa;
  for (const ChamberSample& s : cup.chambers) {
    if (s.t_s < from_s || s.t_s > to_s) continue;
    const double v = mean(s.vacuum_pa);
    if (v < dropped_below_pa) {
      verdict.outcome = TrialOutcome::kFM;
      verdict.phase = Phase::kMove;
      verdict.t_s = s.t_s;
      verdict.value = v;
      verdict.reason = "the mean chamber vacuum fell below the hold level on the way to the bin";
      return verdict;
    }
  }
  verdict.outcome = TrialOutcome::kS;
  verdict.t_s = held->t_s;
  verdict.reason = "held after " + std::to_string(cup.jumps) + " jumps";
  return verdict;
}

}  // namespace pickcell::pcb

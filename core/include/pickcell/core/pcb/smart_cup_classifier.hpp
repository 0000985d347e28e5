#pragma once
// Classifies a smart-cup trial from what the cell measured: the attempts'
// lifted readings, the chamber trace while the board was carried, and the
// robot's payload at the end of the lift that held.
//   S   an attempt held (mean lifted vacuum above the hold level) and the mean
//       chamber vacuum stayed above it through the move to the bin;
//   FL  no attempt held: the time limit or the belt's workspace ran out;
//   FML an attempt held and the payload at the top of its lift weighs more
//       than one board: more than kTwoBoardsRatio times the segmented
//       board's expected mass, plus kTwoBoardsMarginKg for the payload
//       noise (the cup alone cannot tell one board from two stacked ones;
//       the weight can). Judged only when the held attempt's cup lay inside
//       the segmented outline: a cup that jumped off it holds a board of
//       unknown mass;
//   FM  an attempt held, and the vacuum fell below the hold level on the way
//       (by more than the noise threshold: noise alone does not drop a board).

#include "pickcell/core/classification.hpp"
#include "pickcell/core/cycle/trial_record.hpp"
#include "pickcell/core/pcb/smart_cup_params.hpp"
#include "pickcell/core/recipe.hpp"

namespace pickcell::pcb {

/// One board's mass per plan area (kg/m²), what a lift's payload is judged
/// against: a Level 1 baseplate (kPcbBaseplate) is bare 1.6 mm FR-4 at
/// 1850 kg/m³; a Level 2 raw board (kPcbRaw) adds its parts, a mean over a
/// sample of the stream (here the simulator's boards). Throws InvalidInput
/// for a product that is no board.
double board_areal_density_kg_per_m2(ProductKind product);

/// FML: the payload at the end of the held lift exceeds the one board's
/// expected mass (TrialRecord::expected_mass_kg) times this, plus the margin.
/// The ratio covers how far one board's parts and the segmentation stray
/// from the mean density; the margin stands well above the payload noise
/// (2 g a sample; the median of the lift's last 100 ms).
inline constexpr double kTwoBoardsRatio = 1.25;
inline constexpr double kTwoBoardsMarginKg = 0.003;
/// The payload window: the last this-long of the held attempt's lift.
inline constexpr double kLiftPayloadWindowS = 0.1;

/// Trials that did not complete, or carry no smart-cup part, are kAborted. A
/// trial without a payload trace or an expected mass is never FML.
Classification classify_smart_cup_trial(const TrialRecord& record, const SmartCupParams& params);

}  // namespace pickcell::pcb

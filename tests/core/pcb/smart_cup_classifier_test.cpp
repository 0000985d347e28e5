#include "pickcell/core/pcb/smart_cup_classifier.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace pickcell::pcb {
namespace {

PhaseMarker marker(Phase phase, double from_s, double to_s) {
  PhaseMarker m;
  m.phase = phase;
  m.start_s = from_s;
  m.end_s = to_s;
  return m;
}

/// A trial that held on its second attempt and was carried 2..3 s, with the
/// chambers at `carried_pa` through the carry and open in the release after.
TrialRecord held_trial(float carried_pa) {
  TrialRecord r;
  r.kind = CellKind::kPcb;
  r.end_s = 4.0;
  r.phases = {marker(Phase::kLift, 1.0, 2.0), marker(Phase::kMove, 2.0, 2.8),
              marker(Phase::kPlace, 2.8, 3.0), marker(Phase::kRelease, 3.0, 3.2)};
  SmartCupTrial cup;
  SmartCupAttempt miss, hit;
  miss.attempt = 1;
  hit.attempt = 2;
  hit.held = true;
  hit.t_s = 1.5;
  cup.attempts = {miss, hit};
  cup.jumps = 1;
  for (double t = 1.0; t < 3.2; t += 0.01) {
    const bool carried = t >= 2.0 && t <= 3.0;
    const float v = carried ? carried_pa : (t > 3.0 ? 5.0f : 50.0f);
    cup.chambers.push_back({t, {v, v, v, v}});
  }
  r.smart_cup = cup;
  return r;
}

SmartCupParams params() {
  SmartCupParams p;
  p.hold_vacuum_pa = 2000.0;
  p.noise_threshold_pa = 10.0;
  return p;
}

TEST(SmartCupClassifier, HeldAndCarriedIsASuccessWhateverTheChambersReadOutsideTheCarry) {
  const Classification c = classify_smart_cup_trial(held_trial(6000.0f), params());
  EXPECT_EQ(c.outcome, TrialOutcome::kS);
  EXPECT_DOUBLE_EQ(c.t_s, 1.5);
}

// Sensor noise on a seal just above the hold level is no drop; a fall past
// the noise floor is.
TEST(SmartCupClassifier, ADropIsAFallPastTheNoiseBelowTheHoldLevel) {
  EXPECT_EQ(classify_smart_cup_trial(held_trial(1995.0f), params()).outcome, TrialOutcome::kS);
  TrialRecord dropped = held_trial(6000.0f);
  for (auto& s : dropped.smart_cup->chambers)
    if (s.t_s > 2.3 && s.t_s <= 3.0) s.vacuum_pa = {40, 30, 35, 20};
  const Classification c = classify_smart_cup_trial(dropped, params());
  EXPECT_EQ(c.outcome, TrialOutcome::kFM);
  EXPECT_GT(c.t_s, 2.3);
  EXPECT_LT(c.t_s, 2.32);
  EXPECT_EQ(classify_smart_cup_trial(held_trial(1989.0f), params()).outcome, TrialOutcome::kFM);
}

TEST(SmartCupClassifier, NoHeldAttemptIsFLAndAnUnfinishedTrialAborted) {
  TrialRecord r = held_trial(6000.0f);
  r.smart_cup->attempts.back().held = false;
  EXPECT_EQ(classify_smart_cup_trial(r, params()).outcome, TrialOutcome::kFL);
  r.end = TrialEnd::kAborted;
  EXPECT_EQ(classify_smart_cup_trial(r, params()).outcome, TrialOutcome::kAborted);
  TrialRecord meat;
  EXPECT_EQ(classify_smart_cup_trial(meat, params()).outcome, TrialOutcome::kAborted);
}

/// A trial that held on its first attempt at (0.5, 0), inside a 100 x 80 mm
/// outline, lifted 1.0..1.35 s with `lifted_kg` on the robot's payload, one
/// board expected at 24 g; carried at 6 kPa.
TrialRecord weighed_trial(float lifted_kg) {
  TrialRecord r;
  r.kind = CellKind::kPcb;
  r.end_s = 4.0;
  r.expected_mass_kg = 0.024;
  PhaseMarker lift = marker(Phase::kLift, 1.0, 1.35);
  lift.attempt = 1;
  r.phases = {marker(Phase::kAttach, 0.95, 1.0), lift, marker(Phase::kMove, 1.35, 2.8),
              marker(Phase::kPlace, 2.8, 3.0), marker(Phase::kRelease, 3.0, 3.2)};
  SmartCupTrial cup;
  cup.board_outline_m = {{0.45, -0.04}, {0.55, -0.04}, {0.55, 0.04}, {0.45, 0.04}};
  SmartCupAttempt hit;
  hit.attempt = 1;
  hit.held = true;
  hit.t_s = 1.0;
  hit.cup_xy_m = hit.cup_xy_at_capture_m = Vec2(0.5, 0.0);
  cup.attempts = {hit};
  for (double t = 1.0; t < 3.0; t += 0.01) cup.chambers.push_back({t, {6000, 6000, 6000, 6000}});
  r.smart_cup = cup;
  for (int k = 0; k < 400; ++k) {
    const double t = 0.01 * k;
    const bool up = t >= 1.0 && t <= 3.0;
    r.payload.push_back({t, up ? lifted_kg : 0.0f});
  }
  return r;
}

// At the boundary: one board's expected mass times kTwoBoardsRatio plus the
// margin (24 g x 1.25 + 3 g = 33 g).
TEST(SmartCupClassifierFml, APayloadOverOneBoardByTheMarginIsFML) {
  const double limit_kg =
      pickcell::pcb::kTwoBoardsRatio * 0.024 + pickcell::pcb::kTwoBoardsMarginKg;
  const Classification two = classify_smart_cup_trial(weighed_trial(limit_kg + 0.0005), params());
  EXPECT_EQ(two.outcome, TrialOutcome::kFML) << two.reason;
  EXPECT_EQ(two.phase, Phase::kLift);
  EXPECT_DOUBLE_EQ(two.t_s, 1.35);
  EXPECT_NEAR(two.value, limit_kg + 0.0005, 1e-6);
  EXPECT_EQ(classify_smart_cup_trial(weighed_trial(limit_kg - 0.0005), params()).outcome,
            TrialOutcome::kS);
  EXPECT_EQ(classify_smart_cup_trial(weighed_trial(0.024), params()).outcome, TrialOutcome::kS);
}

// The payload that counts is the held attempt's, at the top of its lift: a
// spike elsewhere (the arm's swing) or a second board that slid off before
// the top is not two boards.
TEST(SmartCupClassifierFml, OnlyTheTopOfTheHeldLiftCounts) {
  TrialRecord r = weighed_trial(0.024f);
  for (PayloadSample& p : r.payload)
    if (p.t_s > 1.5 && p.t_s < 2.0) p.mass_kg = 0.08f;  // the swing's acceleration
  for (PayloadSample& p : r.payload)
    if (p.t_s >= 1.0 && p.t_s < 1.2) p.mass_kg = 0.05f;  // came up, slid off
  EXPECT_EQ(classify_smart_cup_trial(r, params()).outcome, TrialOutcome::kS);
  // One sample over the limit in the window is noise: the median decides.
  TrialRecord spike = weighed_trial(0.024f);
  for (PayloadSample& p : spike.payload)
    if (std::abs(p.t_s - 1.3) < 1e-9) p.mass_kg = 0.1f;
  EXPECT_EQ(classify_smart_cup_trial(spike, params()).outcome, TrialOutcome::kS);
}

// Without what the weight is judged against, there is no FML: no expected
// mass (the board was cut by the image edge), no payload trace (stored before
// it was recorded), or a cup that held off the segmented board.
TEST(SmartCupClassifierFml, NoExpectedMassNoPayloadOrACupOffTheBoardIsNeverFML) {
  TrialRecord unknown = weighed_trial(0.06f);
  ASSERT_EQ(classify_smart_cup_trial(unknown, params()).outcome, TrialOutcome::kFML);
  unknown.expected_mass_kg = 0.0;
  EXPECT_EQ(classify_smart_cup_trial(unknown, params()).outcome, TrialOutcome::kS);
  TrialRecord unweighed = weighed_trial(0.06f);
  unweighed.payload.clear();
  EXPECT_EQ(classify_smart_cup_trial(unweighed, params()).outcome, TrialOutcome::kS);
  TrialRecord elsewhere = weighed_trial(0.06f);
  elsewhere.smart_cup->attempts.back().cup_xy_at_capture_m = Vec2(0.6, 0.0);
  EXPECT_EQ(classify_smart_cup_trial(elsewhere, params()).outcome, TrialOutcome::kS);
}

// Two boards up that then drop on the way: FML (two came up) before FM.
TEST(SmartCupClassifierFml, TwoBoardsUpIsFMLEvenIfTheCarryDropsThem) {
  TrialRecord r = weighed_trial(0.06f);
  for (auto& s : r.smart_cup->chambers)
    if (s.t_s > 2.0) s.vacuum_pa = {20, 20, 20, 20};
  EXPECT_EQ(classify_smart_cup_trial(r, params()).outcome, TrialOutcome::kFML);
}

}  // namespace
}  // namespace pickcell::pcb

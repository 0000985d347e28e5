#include "pickcell/core/pcb/regrasp_sequencer.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "pickcell/core/errors.hpp"

namespace pickcell::pcb {
namespace {

AttemptReading reading(double t_s, ChamberVacuum grasp, ChamberVacuum lifted = {5, 5, 5, 5}) {
  AttemptReading r;
  r.t_s = t_s;
  r.grasp_pa = grasp;
  r.lifted_pa = lifted;
  return r;
}

TEST(RegraspSequencer, SucceedsWhenTheLiftedMeanHolds) {
  RegraspSequencer seq(SmartCupParams{}, 0.0, 1);
  seq.start(Vec2(0.4, 0.1), 0.0, 0);
  EXPECT_EQ(seq.approach(0), Vec2(0.4, 0.1));
  // Above 2000 Pa in the lifted pose, whatever the grasp reading.
  const auto& step = seq.on_attempt(reading(1.0, {0, 0, 0, 0}, {1900, 2000, 2100, 2100}));
  EXPECT_EQ(step.status, RegraspStatus::kSucceeded);
  EXPECT_EQ(seq.jumps(), 0);
  // 2000 exactly is not above it.
  seq.start(Vec2(0.4, 0.1), 0.0, 0);
  seq.approach(0);
  EXPECT_EQ(seq.on_attempt(reading(1.0, {}, {2000, 2000, 2000, 2000})).status,
            RegraspStatus::kApproach);
}

// Eq. 2 with v̂ from eq. 1, turned from the tool frame into the base frame.
TEST(RegraspSequencer, HapticJumpIsDeltaLAlongTheDirectionInTheBaseFrame) {
  const double yaw = 0.5 * std::numbers::pi;  // tool x along base y
  RegraspSequencer seq(SmartCupParams{}, yaw, 1);
  seq.start(Vec2(0.4, 0.1), 0.0, 0);
  seq.approach(0);
  // More vacuum in chambers 1 and 4: tool +x, which is base +y here.
  const auto& step = seq.on_attempt(reading(1.0, {900, 100, 100, 900}));
  ASSERT_EQ(step.status, RegraspStatus::kApproach);
  EXPECT_NEAR(step.target_xy_m.x(), 0.4, 1e-12);
  EXPECT_NEAR(step.target_xy_m.y(), 0.1 + 0.005, 1e-12);
  EXPECT_EQ(seq.approach(0), step.target_xy_m);
  EXPECT_EQ(seq.jumps(), 1);
}

TEST(RegraspSequencer, NoDirectionBelowTheNoiseFloorMeansTryingTheSameSpot) {
  RegraspSequencer seq(SmartCupParams{}, 0.0, 1);
  seq.start(Vec2(0.4, 0.1), 0.0, 0);
  seq.approach(0);
  const auto& step = seq.on_attempt(reading(1.0, {3, 8, 1, 9}));
  EXPECT_TRUE(step.direction.isZero());
  EXPECT_EQ(step.target_xy_m, Vec2(0.4, 0.1));
}

TEST(RegraspSequencer, RandomJumpsAreUnitStepsFromTheSeed) {
  SmartCupParams p;
  p.direction = JumpDirection::kRandom;
  auto first_jump = [&](std::uint64_t seed) {
    RegraspSequencer seq(p, 0.0, seed);
    seq.start(Vec2::Zero(), 0.0, 0);
    seq.approach(0);
    return seq.on_attempt(reading(1.0, {900, 100, 100, 900})).target_xy_m;
  };
  const Vec2 a = first_jump(7);
  EXPECT_NEAR(a.norm(), 0.005, 1e-12);
  EXPECT_EQ(first_jump(7), a);
  EXPECT_NE(first_jump(8), a);
}

TEST(RegraspSequencer, StopsAtTheTimeLimit) {
  RegraspSequencer seq(SmartCupParams{}, 0.0, 1);
  seq.start(Vec2::Zero(), 2.0, 0);
  seq.approach(0);
  EXPECT_EQ(seq.on_attempt(reading(11.9, {900, 0, 0, 0})).status, RegraspStatus::kApproach);
  seq.approach(0);
  EXPECT_EQ(seq.on_attempt(reading(12.0, {900, 0, 0, 0})).status, RegraspStatus::kTimedOut);
  EXPECT_EQ(seq.attempts(), 2);
}

// Eqs. 4-5: the next target moves with the belt until the cup comes down.
TEST(RegraspSequencer, OnTheBeltTheTargetIsCarriedByTheEncoderTravel) {
  SmartCupParams p;
  p.station = Station::kBelt;
  p.workspace_start_m = 0.0;
  p.workspace_length_m = 0.53;
  const BeltTracker belt(p);
  RegraspSequencer seq(p, 0.0, 1);
  seq.start(Vec2(0.5, -0.2), 0.0, 0);
  // The first grasp point was seen at count 0; the cup comes down at 10 000.
  const Vec2 x0 = seq.approach(10000);
  EXPECT_NEAR(x0.y(), -0.2 + belt.travel_m(10000), 1e-12);
  const auto& step = seq.on_attempt(reading(1.0, {900, 100, 100, 900}));  // +x
  EXPECT_EQ(step.at_count, 10000);
  const Vec2 x1 = seq.approach(10600);
  EXPECT_NEAR(x1.x(), x0.x() + 0.005, 1e-12);
  EXPECT_NEAR(x1.y(), x0.y() + belt.travel_m(600), 1e-12);
}

TEST(RegraspSequencer, OnTheBeltATargetPastTheWorkspaceEndIsOut) {
  SmartCupParams p;
  p.station = Station::kBelt;
  const BeltTracker belt(p);
  RegraspSequencer seq(p, 0.0, 1);
  seq.start(Vec2(0.5, 0.0), 0.0, 0);
  const auto end_count = static_cast<std::int64_t>(0.53 / belt.metres_per_pulse());
  EXPECT_FALSE(seq.beyond_workspace(end_count - 5));
  EXPECT_TRUE(seq.beyond_workspace(end_count + 5));
  // The table has no workspace end.
  RegraspSequencer table(SmartCupParams{}, 0.0, 1);
  table.start(Vec2(0.5, 9.0), 0.0, 0);
  EXPECT_FALSE(table.beyond_workspace(end_count * 10));
}

TEST(RegraspSequencer, AdaptiveStepShortensTheJumpWhenTheCupComesBack) {
  SmartCupParams p;
  p.adaptive_step = true;
  RegraspSequencer seq(p, 0.0, 1);
  seq.start(Vec2::Zero(), 0.0, 0);
  seq.approach(0);
  // A reads "go +x", B reads "go -x": the plain haptic search would go back to A.
  const auto& s1 = seq.on_attempt(reading(1.0, {900, 300, 300, 900}));
  EXPECT_FALSE(s1.adapted);
  EXPECT_NEAR(s1.target_xy_m.x(), 0.005, 1e-12);
  seq.approach(0);
  const auto& s2 = seq.on_attempt(reading(2.0, {300, 900, 900, 300}));
  EXPECT_TRUE(s2.adapted);
  EXPECT_NEAR(s2.step_m, 0.0025, 1e-12);
  EXPECT_NEAR(s2.target_xy_m.x(), 0.0025, 1e-12);  // between the two spots
}

TEST(RegraspSequencer, AdaptiveStepTurnsOffALineThatKeepsOscillating) {
  SmartCupParams p;
  p.adaptive_step = true;
  p.adaptive_step_scale = 1.0;  // so the first oscillation does not shorten
  RegraspSequencer seq(p, 0.0, 1);
  seq.start(Vec2::Zero(), 0.0, 0);
  const ChamberVacuum plus_x{900, 300, 300, 900}, minus_x{300, 900, 900, 300};
  seq.approach(0);
  seq.on_attempt(reading(1.0, plus_x));
  seq.approach(0);
  seq.on_attempt(reading(2.0, minus_x));  // first oscillation: back to A
  seq.approach(0);
  const auto& s3 = seq.on_attempt(reading(3.0, plus_x));  // second: turned 90 degrees
  EXPECT_TRUE(s3.adapted);
  EXPECT_NEAR(std::abs(s3.direction.y()), 1.0, 1e-12);
  EXPECT_NEAR(s3.direction.x(), 0.0, 1e-12);
}

TEST(RegraspSequencer, AdaptiveStepLeapsOffATallPartWhenEveryChamberIsOpen) {
  SmartCupParams p;
  p.adaptive_step = true;
  RegraspSequencer seq(p, 0.0, 1);
  seq.start(Vec2::Zero(), 0.0, 0);
  seq.approach(0);
  const auto& step = seq.on_attempt(reading(1.0, {80, 50, 50, 80}));  // hovering
  EXPECT_TRUE(step.adapted);
  EXPECT_NEAR(step.step_m, 3.0 * 0.005, 1e-12);
  EXPECT_NEAR(step.target_xy_m.x(), 0.015, 1e-12);
}

TEST(RegraspSequencer, AdaptiveStepGivesAStalledSearchADirection) {
  SmartCupParams p;
  p.adaptive_step = true;
  RegraspSequencer seq(p, 0.0, 1);
  seq.start(Vec2::Zero(), 0.0, 0);
  seq.approach(0);
  const auto& step = seq.on_attempt(reading(1.0, {3, 2, 1, 4}));  // all in the noise
  EXPECT_NEAR(step.direction.norm(), 1.0, 1e-12);
  EXPECT_GT(step.target_xy_m.norm(), 0.004);
}

TEST(RegraspSequencer, RefusesParametersOutOfRange) {
  SmartCupParams p;
  p.step_m = -1.0;
  EXPECT_THROW(RegraspSequencer(p, 0.0, 1), InvalidInput);
}

}  // namespace
}  // namespace pickcell::pcb

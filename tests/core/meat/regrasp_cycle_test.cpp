// Regrasp on the simulated cell: a failed attach is released and planned again
// from a new capture, every attempt is recorded, and over a few hundred trials
// the regrasp recipes fail less often than their plain ones by what issue 10
// asks (5 points for the flat grasp, 4 for the rolling lift), at least two
// standard errors apart. The thresholds are the issue's, not today's numbers:
// the sim's physics may move them.

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <map>

#include "pickcell/core/meat/pick_cycle.hpp"
#include "sim_runs.hpp"

namespace pickcell {
namespace {

constexpr double kCycleHold_pa = 40e3;  // CycleSettings::hold_threshold_pa

/// Runs trials until one takes more than one attempt (at most `limit`).
std::optional<TrialRecord> first_regrasped(const Recipe& recipe, std::uint64_t seed, int limit) {
  sim::SimRig rig(recipe, seed);
  for (int i = 0; i < limit; ++i) {
    TrialRecord record = rig.cycle.run_trial(recipe, static_cast<std::uint64_t>(i));
    if (record.attempts() > 1) return record;
  }
  return std::nullopt;
}

TEST(RegraspCycle, AFailedAttachIsReleasedRecordedAndPlannedAgainFromANewCapture) {
  const Recipe recipe = test::recipe("belly-flat-regrasp");
  const auto record = first_regrasped(recipe, 1, 30);
  ASSERT_TRUE(record.has_value()) << "no trial regrasped in 30";
  ASSERT_EQ(record->end, TrialEnd::kCompleted) << record->message;
  ASSERT_LE(record->attempts(), recipe.regrasp.max_attempts);
  const AttemptRecord& first = record->released_attempts.front();
  EXPECT_EQ(first.attempt, 1);
  EXPECT_DOUBLE_EQ(first.start_s, record->start_s);
  // The released attempt: captured, planned, approached, attached, then let go
  // where it lay and went back for a new capture.
  const std::vector<Phase> released = {Phase::kCapture, Phase::kPlan,    Phase::kApproach,
                                       Phase::kAttach,  Phase::kRelease, Phase::kReturn};
  ASSERT_EQ(first.phases.size(), released.size());
  for (std::size_t i = 0; i < released.size(); ++i) {
    EXPECT_EQ(first.phases[i].phase, released[i]) << i;
    EXPECT_EQ(first.phases[i].attempt, 1);
  }
  // What failed is what the signals showed: the named cups were below the
  // hold level when the attach time ran out, the others at or above it.
  ASSERT_FALSE(first.failed_cups.empty());
  ASSERT_EQ(first.attach_vacuum_pa.size(), 3u);
  for (std::size_t c = 0; c < 3; ++c) {
    const bool failed = std::find(first.failed_cups.begin(), first.failed_cups.end(),
                                  static_cast<int>(c)) != first.failed_cups.end();
    EXPECT_EQ(failed, first.attach_vacuum_pa[c] < kCycleHold_pa) << "cup " << c;
  }
  ASSERT_FALSE(first.vacuum.empty());
  EXPECT_LE(first.vacuum.back().t_s, first.end_s + 1e-9);
  ASSERT_TRUE(first.plan.has_value());
  EXPECT_EQ(first.strategy, Strategy::kFlat);
  EXPECT_EQ(first.plan->strategy, Strategy::kFlat);
  EXPECT_EQ(first.next_change, "flat grasp retried as a rolling lift");
  // The final attempt plans anew (the rolling lift) from its own capture, and
  // its record holds only its own phases and samples.
  ASSERT_TRUE(record->plan.has_value());
  EXPECT_EQ(record->plan->strategy, Strategy::kRolling);
  EXPECT_TRUE(record->plan->X_cloud_via.has_value());
  ASSERT_FALSE(record->phases.empty());
  EXPECT_EQ(record->phases.front().phase, Phase::kCapture);
  EXPECT_GE(record->phases.front().start_s, record->released_attempts.back().end_s - 1e-9);
  for (const PhaseMarker& m : record->phases) EXPECT_EQ(m.attempt, record->attempts());
  ASSERT_FALSE(record->vacuum.empty());
  EXPECT_GE(record->vacuum.front().t_s, record->released_attempts.back().end_s - 1e-9);
  EXPECT_EQ(record->phases.back().phase, Phase::kReturn);
}

TEST(RegraspCycle, WithoutTheOptionAFailedAttachIsLiftedAsBefore) {
  // The same seed as above: attaches time out here too, and are lifted anyway.
  const Recipe recipe = test::recipe("belly-flat");
  ASSERT_EQ(recipe.regrasp.max_attempts, 1);
  sim::SimRig rig(recipe, 1);
  int timed_out = 0;
  for (int i = 0; i < 30; ++i) {
    const TrialRecord record = rig.cycle.run_trial(recipe, static_cast<std::uint64_t>(i));
    EXPECT_EQ(record.attempts(), 1);
    timed_out += record.attach_timed_out ? 1 : 0;
    if (record.attach_timed_out) {
      ASSERT_GE(record.phases.size(), 5u);
      EXPECT_EQ(record.phases[4].phase, Phase::kLift);
    }
  }
  EXPECT_GT(timed_out, 0) << "no attach timed out: this test shows nothing";
}

/// A run's ground-truth outcomes, attempts and mean cycle time.
struct RegraspRun {
  test::OutcomeCounts counts;
  std::map<int, int> attempts;
  double mean_cycle_s = 0.0;
};

RegraspRun run(const std::string& name, int trials, std::uint64_t seed) {
  const Recipe recipe = test::recipe(name);
  sim::SimRig rig(recipe, seed);
  RegraspRun out;
  double cycle_sum = 0.0;
  for (int i = 0; i < trials; ++i) {
    const TrialRecord record = rig.cycle.run_trial(recipe, static_cast<std::uint64_t>(i));
    const sim::GroundTruth truth = rig.cell.world().ground_truth();
    out.counts.by_class[std::string(sim::to_string(truth.outcome))]++;
    ++out.counts.trials;
    out.attempts[record.attempts()]++;
    cycle_sum += record.duration_s();
  }
  out.mean_cycle_s = cycle_sum / trials;
  return out;
}

void expect_gain(const std::string& plain_name, double required_points) {
  // A seed no other test uses; 300 trials keep two standard errors of the
  // difference near 6 points for the flat grasp and 4 for the rolling lift.
  constexpr int kTrials = 300;
  constexpr std::uint64_t kSeed = 23;
  RegraspRun plain = run(plain_name, kTrials, kSeed);
  RegraspRun regrasp = run(plain_name + "-regrasp", kTrials, kSeed);
  const double gain = plain.counts.failure_rate() - regrasp.counts.failure_rate();
  const double apart = test::standard_errors_apart(plain.counts, regrasp.counts, "total");
  std::printf(
      "%s: failure %.1f%% -> %.1f%% with regrasp (gain %.1f points, %.1f SE); mean cycle "
      "%.2f s -> %.2f s; attempts 1/2/3: %d/%d/%d\n",
      plain_name.c_str(), 100 * plain.counts.failure_rate(), 100 * regrasp.counts.failure_rate(),
      100 * gain, apart, plain.mean_cycle_s, regrasp.mean_cycle_s, regrasp.attempts[1],
      regrasp.attempts[2], regrasp.attempts[3]);
  EXPECT_GE(gain, required_points / 100.0);
  EXPECT_GE(apart, 2.0);
  EXPECT_EQ(plain.attempts.at(1), kTrials);
  // The regrasp recipe used its attempts, and no more than it has.
  EXPECT_GT(regrasp.attempts[2], 0);
  EXPECT_GT(regrasp.attempts[3], 0);
  EXPECT_EQ(regrasp.attempts[1] + regrasp.attempts[2] + regrasp.attempts[3], kTrials);
  // Each attempt costs a capture, a plan, an approach and a release: the cycle gets longer.
  EXPECT_GT(regrasp.mean_cycle_s, plain.mean_cycle_s);
}

TEST(RegraspGain, FlatGraspFailsAtLeastFivePointsLessOften) { expect_gain("belly-flat", 5.0); }

TEST(RegraspGain, RollingLiftFailsAtLeastFourPointsLessOften) { expect_gain("belly-rolling", 4.0); }

}  // namespace
}  // namespace pickcell

#include "pickcell/core/classify/trial_classifier.hpp"

#include <gtest/gtest.h>

#include <cstdio>

#include "sim_runs.hpp"

namespace pickcell {
namespace {

/// A completed trial with hand-made signals: three cups at `levels(t)`.
TrialRecord synthetic_trial(const std::function<float(int cup, double t)>& level,
                            double payload_kg) {
  TrialRecord r;
  r.end = TrialEnd::kCompleted;
  r.expected_mass_kg = 4.0;
  r.phases = {{Phase::kAttach, 0.0, 1.0},
              {Phase::kLift, 1.0, 2.0},
              {Phase::kMove, 2.0, 3.0},
              {Phase::kPlace, 3.0, 3.5},
              {Phase::kRelease, 3.5, 3.8}};
  for (double t = 0.0; t <= 3.8; t += 0.002) {
    for (int c = 0; c < 3; ++c) r.vacuum.push_back({t, static_cast<std::uint8_t>(c), level(c, t)});
    r.payload.push_back({t, static_cast<float>(t >= 1.5 ? payload_kg : 0.0)});
  }
  return r;
}

float rise(double t) {
  return t < 0.3 ? 0.0f : static_cast<float>(std::min(60e3, (t - 0.3) * 200e3));
}

TEST(TrialClassifier, ClassesFromHandMadeSignals) {
  const SignalThresholds th;
  auto good = [](int, double t) { return rise(t); };
  EXPECT_EQ(classify_trial(synthetic_trial(good, 4.1), th).outcome, TrialOutcome::kS);

  auto never = [](int c, double t) { return c == 1 ? 2000.0f : rise(t); };
  const Classification fl = classify_trial(synthetic_trial(never, 4.1), th);
  EXPECT_EQ(fl.outcome, TrialOutcome::kFL);
  EXPECT_EQ(fl.cup, 1);
  EXPECT_NE(fl.reason.find("never reached"), std::string::npos);

  auto lost_in_lift = [](int c, double t) { return c == 2 && t > 1.4 ? 500.0f : rise(t); };
  const Classification fl2 = classify_trial(synthetic_trial(lost_in_lift, 4.1), th);
  EXPECT_EQ(fl2.outcome, TrialOutcome::kFL);
  EXPECT_EQ(fl2.phase, Phase::kLift);
  EXPECT_NEAR(fl2.t_s, 1.4, 0.01);

  auto lost_in_move = [](int c, double t) { return c == 0 && t > 2.5 ? 500.0f : rise(t); };
  const Classification fm = classify_trial(synthetic_trial(lost_in_move, 4.1), th);
  EXPECT_EQ(fm.outcome, TrialOutcome::kFM);
  EXPECT_EQ(fm.cup, 0);
  EXPECT_EQ(fm.phase, Phase::kMove);

  const Classification fml = classify_trial(synthetic_trial(good, 8.5), th);
  EXPECT_EQ(fml.outcome, TrialOutcome::kFML);
  EXPECT_NEAR(fml.value, 8.5, 1e-6);

  // The release is not a loss.
  auto released = [](int, double t) { return t > 3.5 ? 0.0f : rise(t); };
  EXPECT_EQ(classify_trial(synthetic_trial(released, 4.1), th).outcome, TrialOutcome::kS);
}

TEST(TrialClassifier, HysteresisIgnoresDipsAboveTheLossLevel) {
  SignalThresholds th;
  th.hold_pa = 20e3;
  th.hold_hysteresis_pa = 5e3;
  auto dipping = [](int c, double t) { return c == 0 && t > 2.2 && t < 2.4 ? 16e3f : rise(t); };
  EXPECT_EQ(classify_trial(synthetic_trial(dipping, 4.1), th).outcome, TrialOutcome::kS);
  auto falling = [](int c, double t) { return c == 0 && t > 2.2 ? 14e3f : rise(t); };
  EXPECT_EQ(classify_trial(synthetic_trial(falling, 4.1), th).outcome, TrialOutcome::kFM);
}

TEST(TraceAnalytics, RiseTimesLeakAndLeakageClass) {
  // Rises at 200 kPa/s from t = 0.3 s; falls 15 kPa/s (150 mbar/s) during the move.
  auto leaking = [](int, double t) {
    return t < 2.0 ? rise(t) : static_cast<float>(60e3 - (t - 2.0) * 15e3);
  };
  const TrialRecord r = synthetic_trial(leaking, 4.1);
  SignalThresholds th;
  const TrialAnalytics a = analyse_traces(r, th);
  ASSERT_TRUE(a.cups[0].t0_s && a.cups[0].t1_s);
  EXPECT_NEAR(*a.cups[0].t0_s, 0.3 + 3e3 / 200e3, 0.003);
  EXPECT_NEAR(*a.cups[0].t1_s, 0.3 + 6e3 / 200e3, 0.003);
  EXPECT_NEAR(a.cups[0].equilibrium_pa, 60e3, 1.0);
  EXPECT_NEAR(a.cups[0].leak_mbar_per_s, 150.0, 1.0);
  EXPECT_EQ(a.cups[0].leakage, LeakageClass::kMedium);
  EXPECT_TRUE(a.cups[0].leakage_over_limit);
  EXPECT_NEAR(a.cups[0].min_during_move_pa, 45e3, 100.0);
  EXPECT_EQ(leakage_class(50), LeakageClass::kTight);
  EXPECT_EQ(leakage_class(100), LeakageClass::kLow);
  EXPECT_EQ(leakage_class(250), LeakageClass::kHigh);
}

/// Agreement with the simulator's ground truth over 1000 seeded trials.
TEST(TrialClassifier, AgreesWithTheSimulatorOnAThousandTrials) {
  const char* classes[] = {"S", "FL", "FM", "FML"};
  int confusion[4][5] = {};  // truth × classified (S, FL, FM, FML, aborted)
  int agree = 0;
  int total = 0;
  const std::pair<const char*, int> runs[] = {{"belly-flat", 300},
                                              {"belly-rolling", 300},
                                              {"belly-skin-rolling", 150},
                                              {"loin-rolling", 125},
                                              {"back-rolling", 125}};
  for (const auto& [name, trials] : runs) {
    const Recipe recipe = test::recipe(name);
    sim::SimRig rig(recipe, 77);
    for (int i = 0; i < trials; ++i) {
      const TrialRecord record = rig.cycle.run_trial(recipe, static_cast<std::uint64_t>(i));
      const auto truth = rig.cell.world().ground_truth().outcome;
      const Classification verdict = classify_trial(record, recipe.signals);
      const int t = truth == sim::GroundTruth::Outcome::kS    ? 0
                    : truth == sim::GroundTruth::Outcome::kFL ? 1
                    : truth == sim::GroundTruth::Outcome::kFM ? 2
                                                              : 3;
      const int v = static_cast<int>(verdict.outcome);
      ++confusion[t][v];
      agree += (t == v) ? 1 : 0;
      ++total;
    }
  }
  std::printf("truth \\ classified:   S    FL    FM   FML  aborted\n");
  for (int t = 0; t < 4; ++t) {
    std::printf("%-18s %5d %5d %5d %5d %5d\n", classes[t], confusion[t][0], confusion[t][1],
                confusion[t][2], confusion[t][3], confusion[t][4]);
  }
  std::printf("agreement %d of %d (%.1f%%)\n", agree, total, 100.0 * agree / total);
  EXPECT_EQ(total, 1000);
  EXPECT_GE(agree, 980);
}

}  // namespace
}  // namespace pickcell

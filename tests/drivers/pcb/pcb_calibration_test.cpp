// The PCB paper's Figs. 9-10 and the orderings, over 400 seeded
// trials per configuration (seeds 1000-1399). Each test runs only the
// configurations it checks, so ctest can run them apart.
// The measured table: build/release/tests/pcb_calibration 400

#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "pcb_configs.hpp"

namespace pickcell::sim::pcb {
namespace {

constexpr int kTrials = 400;
constexpr std::uint64_t kSeed = 1000;
constexpr double kTolerancePct = 8.0;

struct Measured {
  PcbConfig config;
  PcbTrialStats stats;
  double first_pct() const { return 100.0 * stats.first_attempt_rate(); }
  double final_pct() const { return 100.0 * stats.success_rate(); }
  double within_pct(int jumps) const { return 100.0 * stats.success_within(jumps); }
};

Measured measure(const std::string& name) {
  for (const PcbConfig& c : pcb_configs())
    if (name == c.name) return {c, run_pcb_trials(c.params, c.level, kTrials, kSeed)};
  ADD_FAILURE() << "no configuration " << name;
  return {};
}

void expect_paper(const Measured& m) {
  if (m.config.paper_first_pct >= 0.0) {
    EXPECT_NEAR(m.first_pct(), m.config.paper_first_pct, kTolerancePct) << m.config.name;
  }
  if (m.config.paper_final_pct >= 0.0) {
    EXPECT_NEAR(m.final_pct(), m.config.paper_final_pct, kTolerancePct) << m.config.name;
  }
}

TEST(PcbCalibration, TableLevel1HapticAndRandomAlike) {
  const Measured h = measure("pcb-l1-table-haptic"), r = measure("pcb-l1-table-random");
  expect_paper(h);
  expect_paper(r);
  EXPECT_LE(std::abs(h.final_pct() - r.final_pct()), 6.0);
}

TEST(PcbCalibration, TableLevel2HapticFarAheadAndSteepFirst) {
  const Measured h = measure("pcb-l2-table-haptic"), r = measure("pcb-l2-table-random");
  expect_paper(h);
  expect_paper(r);
  EXPECT_GE(h.final_pct() - r.final_pct(), 15.0);
  // Fig. 9f: haptic climbs steeply over the first four jumps, then flattens;
  // random climbs about linearly, and keeps on climbing.
  const double h_early = h.within_pct(4) - h.within_pct(0);
  const double h_late = h.within_pct(8) - h.within_pct(4);
  const double r_early = r.within_pct(4) - r.within_pct(0);
  const double r_late = r.within_pct(8) - r.within_pct(4);
  EXPECT_GE(h_early, 2.0 * r_early);
  EXPECT_LT(h_late, 0.5 * h_early);
  EXPECT_GT(r_late, 0.5 * r_early);
  EXPECT_LT(r_late, 2.0 * r_early);
}

TEST(PcbCalibration, BeltLevel1) {
  expect_paper(measure("pcb-l1-belt-haptic"));
  expect_paper(measure("pcb-l1-belt-random"));
}

// The paper's null result: on the belt the stale reading makes haptic jumps
// little better than random ones.
TEST(PcbCalibration, BeltLevel2HapticAboutRandom) {
  const Measured h = measure("pcb-l2-belt-haptic"), r = measure("pcb-l2-belt-random");
  expect_paper(h);
  expect_paper(r);
  EXPECT_LE(std::abs(h.final_pct() - r.final_pct()), 10.0);
}

TEST(PcbCalibration, AdaptiveStepBeatsPlainHapticOnRawBoards) {
  const Measured a = measure("pcb-l2-table-adaptive"), h = measure("pcb-l2-table-haptic");
  EXPECT_GE(a.final_pct() - h.final_pct(), 5.0);
}

TEST(PcbCalibration, TrackingTheBeltDuringThePauseBeatsRandom) {
  const Measured t = measure("pcb-l2-belt-tracking"), r = measure("pcb-l2-belt-random");
  EXPECT_GE(t.final_pct() - r.final_pct(), 12.0);
}

}  // namespace
}  // namespace pickcell::sim::pcb

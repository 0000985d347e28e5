// The food paper's calibration batches on the simulated cell (§4): seeded,
// counted apart (rejected, missed, picked), and the picked products' outcome
// from the transition's mechanism alone, against the paper's failure rates
// where the model reaches them (README says where it does not), and the
// adaptive grasp against the fixed vector (§7). 2000 trials a batch, as the
// issue asks; a fixed batch takes about 0.25 s, an adaptive one about 1.5 s.

#include "pickcell/drivers/sim/food/food_batch.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <map>

#include "pickcell/core/errors.hpp"
#include "pickcell/core/food/food_recipes.hpp"

namespace pickcell::sim::food {
namespace {

using pickcell::food::FoodCellParams;
using pickcell::food::FoodProduct;
using pickcell::food::standard_food_params;

FoodCellParams burgers(double reject_limit) {
  FoodCellParams p = standard_food_params(FoodProduct::kBurger);
  p.reject_size_deviation = reject_limit;
  return p;
}

void print(const char* what, const FoodBatchResult& r) {
  std::printf("%-24s picked %d failed %d (%.2f%%) rejected %d missed %d |F| %.2f N\n", what,
              r.picked(), r.failed, 100.0 * r.failure_rate(), r.rejected(), r.missed,
              r.mean_imbalance_n);
}

TEST(FoodBatch, ASeedGivesTheSameBatchAndAnotherSeedAnother) {
  const FoodBatchResult a = run_food_batch(burgers(0.07), {300, 5, {}, {}});
  const FoodBatchResult b = run_food_batch(burgers(0.07), {300, 5, {}, {}});
  const FoodBatchResult c = run_food_batch(burgers(0.07), {300, 6, {}, {}});
  EXPECT_EQ(a.held, b.held);
  EXPECT_EQ(a.failed, b.failed);
  EXPECT_EQ(a.missed, b.missed);
  EXPECT_DOUBLE_EQ(a.mean_imbalance_n, b.mean_imbalance_n);
  EXPECT_NE(a.mean_imbalance_n, c.mean_imbalance_n);
}

TEST(FoodBatch, EveryProductIsPickedRejectedOrMissed) {
  FoodCellParams p = burgers(0.07);
  p.size_sd = 0.04;
  const FoodBatchResult r = run_food_batch(p, {2000, 3, {}, {}});
  print("spread 4%, limit 7%", r);
  EXPECT_EQ(r.trials, r.picked() + r.rejected() + r.missed);
  EXPECT_GT(r.rejected_size, 0);
  EXPECT_GT(r.picked(), 0);
  int failures = 0;
  for (const auto& [end, n] : r.failures) failures += n;
  EXPECT_EQ(failures, r.failed);
  // No limit: none rejected for size.
  p.reject_size_deviation = 0.0;
  EXPECT_EQ(run_food_batch(p, {2000, 3, {}, {}}).rejected_size, 0);
}

TEST(FoodBatch, EachProductsRecordAgreesWithTheCounts) {
  FoodCellParams p = burgers(0.07);
  p.size_sd = 0.04;
  const FoodBatchRun run = run_food_batch_trials(p, {600, 8, {}, {}});
  ASSERT_EQ(run.trials.size(), 600u);
  std::map<FoodFate, int> fates;
  int held = 0;
  double last_capture_s = -1.0;
  for (const FoodTrial& t : run.trials) {
    ++fates[t.fate];
    held += t.presence() ? 1 : 0;
    EXPECT_GT(t.capture_t_s, last_capture_s);
    last_capture_s = t.capture_t_s;
    if (t.fate == FoodFate::kRejectedSize) {
      EXPECT_GT(t.size_deviation, 0.07);
    }
    if (t.fate == FoodFate::kPicked) {
      EXPECT_GT(t.pick_t_s, t.capture_t_s);
      // The robot closed the fingers downstream of the camera.
      EXPECT_GT(t.grasp_executed.origin.x(), t.grasp_planned.origin.x() + 0.3);
    }
  }
  EXPECT_EQ(held, run.summary.held);
  EXPECT_EQ(fates[FoodFate::kPicked], run.summary.picked());
  EXPECT_EQ(fates[FoodFate::kRejectedSize], run.summary.rejected_size);
  EXPECT_EQ(fates[FoodFate::kRejectedInfeasible], run.summary.rejected_infeasible);
  EXPECT_EQ(fates[FoodFate::kRejectedRisk], run.summary.rejected_risk);
  EXPECT_EQ(fates[FoodFate::kMissed], run.summary.missed);
  EXPECT_EQ(run_food_batch(p, {600, 8, {}, {}}).held, run.summary.held);
}

TEST(FoodBatch, AnInfeasiblePlannedGraspIsNotExecuted) {
  // A ring tolerance of ±0.5 mm: a 2% spread puts many fingertips of the
  // grasp planned on the measured outline off the ring. Those products are
  // rejected at the camera, counted apart from the size and risk rejections,
  // and never reach the robot.
  FoodCellParams p = burgers(0.0);
  p.gripper.ring_inner_tol_m = 0.0005;
  p.gripper.ring_outer_tol_m = 0.0005;
  const FoodBatchRun run = run_food_batch_trials(p, {600, 8, {}, {}});
  const FoodBatchResult& r = run.summary;
  print("ring ±0.5 mm", r);
  EXPECT_GT(r.rejected_infeasible, 50);
  EXPECT_EQ(r.rejected_size, 0);
  EXPECT_EQ(r.rejected(), r.rejected_size + r.rejected_infeasible + r.rejected_risk);
  EXPECT_EQ(r.trials, r.picked() + r.rejected() + r.missed);
  int infeasible = 0;
  for (const FoodTrial& t : run.trials) {
    if (t.fate != FoodFate::kRejectedInfeasible) {
      EXPECT_TRUE(t.infeasible.empty());
      continue;
    }
    ++infeasible;
    EXPECT_NE(t.infeasible.find("outside the grasp ring"), std::string::npos) << t.infeasible;
    EXPECT_FALSE(t.presence());
    EXPECT_EQ(t.pick_t_s, 0.0);  // never picked: no pick, no transition
    EXPECT_EQ(t.transition.steps, 0);
  }
  EXPECT_EQ(infeasible, r.rejected_infeasible);
  // The recipe's own tolerances: none of these burgers' grasps is infeasible.
  EXPECT_EQ(run_food_batch(burgers(0.0), {600, 8, {}, {}}).rejected_infeasible, 0);
}

TEST(FoodBatch, TheSevenPercentLimitRejectsTheProductsMeasuredBeyondIt) {
  // A batch 10% wide: nearly all are beyond 7% and rejected; at 15% none are.
  FoodCellParams p = burgers(0.07);
  p.size_sd = 0.01;
  const FoodBatchResult wide = run_food_batch(p, {500, 4, {0.0, 0.10, 0.0}, {}});
  EXPECT_GT(wide.rejected_size, 450);
  p.reject_size_deviation = 0.15;
  EXPECT_EQ(run_food_batch(p, {500, 4, {0.0, 0.10, 0.0}, {}}).rejected_size, 0);
}

TEST(FoodBatch, ABurgersImbalanceAtSevenPercentIsThePapers) {
  FoodCellParams p = burgers(0.0);
  p.size_sd = 0.0;
  const FoodBatchResult standard = run_food_batch(p, {400, 2, {}, {}});
  const FoodBatchResult wide = run_food_batch(p, {400, 2, {0.0, 0.07, 0.0}, {}});
  print("exact standard", standard);
  print("exact short axis +7%", wide);
  // Placement errors alone push a standard burger too; 7% adds the paper's
  // 2.3 N in y to them.
  EXPECT_GT(wide.mean_imbalance_n, standard.mean_imbalance_n + 0.5);
}

FoodBatchResult batch(FoodCellParams p, std::uint64_t seed, double width_offset) {
  return run_food_batch(p, {2000, seed, {0.0, width_offset, 0.0}, {}});
}

TEST(FoodBatch, StandardBurgersFailUnderOneInAThousand) {
  // The paper: "better than 0.1%" at standard size. No rejection limit, so
  // every product of the natural 2% spread is picked.
  for (const std::uint64_t seed : {1u, 2u}) {
    const FoodBatchResult r = batch(burgers(0.0), seed, 0.0);
    print(seed == 1 ? "standard, seed 1" : "standard, seed 2", r);
    EXPECT_GT(r.picked(), 1000);
    EXPECT_LT(r.failure_rate(), 0.001) << seed;
  }
}

TEST(FoodBatch, BurgersWithAShortAxisSevenPercentNarrowFailAsThePapersDo) {
  // The paper: 2.3 N of imbalance in y, a short axis 7% off: 0.6% (band
  // 0.3-1.5%). The narrow burger's shove carries the side fingers' tips the
  // way their inclination already shears them; the wide one's (+7%) against
  // it, and on the wide side the model's failures stay near zero.
  for (const std::uint64_t seed : {1u, 2u}) {
    const FoodBatchResult narrow = batch(burgers(0.0), seed, -0.07);
    const FoodBatchResult wide = batch(burgers(0.0), seed, 0.07);
    print("short axis -7%", narrow);
    print("short axis +7%", wide);
    EXPECT_GE(narrow.failure_rate(), 0.003) << seed;
    EXPECT_LE(narrow.failure_rate(), 0.015) << seed;
    EXPECT_LT(wide.failure_rate(), narrow.failure_rate()) << seed;
    // Their failures are the transition's: a contact let go as the product moved.
    EXPECT_EQ(narrow.failures.count("no_grasp"), 0u);
  }
}

TEST(FoodBatch, WithTheSevenPercentLimitThePickedFailAtMostSixInAThousand) {
  // A batch of twice the natural spread: a sixth of it beyond 7%.
  for (const std::uint64_t seed : {1u, 2u}) {
    FoodCellParams p = burgers(0.07);
    p.size_sd = 0.04;
    const FoodBatchResult limited = batch(p, seed, 0.0);
    p.reject_size_deviation = 0.0;
    const FoodBatchResult all = batch(p, seed, 0.0);
    print("spread 4%, limit 7%", limited);
    print("spread 4%, no limit", all);
    EXPECT_GT(limited.rejected_size, 200) << seed;
    EXPECT_LE(limited.failure_rate(), 0.006) << seed;
    EXPECT_GT(all.failure_rate(), limited.failure_rate()) << seed;
  }
}

FoodCellParams adaptive(FoodCellParams p) {
  p.grasp = pickcell::food::GraspMode::kAdaptive;
  return p;
}

TEST(FoodBatch, StandardFilletsFailWellUnderOnePercent) {
  // Fillets of the standard size with their natural edge (0.8 mm of lumps):
  // the grasp chosen off-line (both side contacts 23° off their fingers, in
  // μ 0.8's 38.7° cone) holds them. With their natural 2% spread per axis
  // the fixed vector's grasp is deformed: a fillet longer than its model has
  // its head further from the centroid (about 67 mm) and the head finger
  // reaches further by that share, a few newtons of push along the axis
  // that slips the side fingers; the adaptive grasp takes it out.
  FoodCellParams p = standard_food_params(FoodProduct::kFillet);
  p.reject_size_deviation = 0.0;
  FoodCellParams standard = p;
  standard.size_sd = 0.0;
  for (const std::uint64_t seed : {1u, 2u}) {
    const FoodBatchResult r = batch(standard, seed, 0.0);
    print(seed == 1 ? "fillets standard, seed 1" : "fillets standard, seed 2", r);
    EXPECT_GT(r.picked(), 1000);
    EXPECT_LT(r.failure_rate(), 0.003) << seed;
    EXPECT_LT(r.rejected(), 20) << seed;
  }
  const FoodBatchResult spread = batch(p, 1, 0.0);
  const FoodBatchResult searched = batch(adaptive(p), 1, 0.0);
  print("fillets 2% spread, fixed", spread);
  print("fillets 2% spread, adapt", searched);
  EXPECT_GT(spread.failure_rate(), 3.0 * batch(standard, 1, 0.0).failure_rate());
  EXPECT_LE(searched.failure_rate(), 0.5 * spread.failure_rate());
}

TEST(FoodBatch, OnBurgersTenPercentOffTheAdaptiveGraspFailsAtMostHalfAsOften) {
  // 10% narrow: the fixed vector's grasp is deformed and fails a few per
  // cent; the adaptive grasp, searched on the measured outline, takes the
  // size's share of the imbalance out. (10% wide: neither fails, printed.)
  const FoodBatchResult fixed = batch(burgers(0.0), 1, -0.10);
  const FoodBatchResult searched = batch(adaptive(burgers(0.0)), 1, -0.10);
  print("-10%, fixed", fixed);
  print("-10%, adaptive", searched);
  print("+10%, fixed", batch(burgers(0.0), 1, 0.10));
  print("+10%, adaptive", batch(adaptive(burgers(0.0)), 1, 0.10));
  EXPECT_GT(fixed.failed, 20);
  EXPECT_LE(searched.failure_rate(), 0.5 * fixed.failure_rate());
  EXPECT_LT(searched.mean_imbalance_n, 0.5 * fixed.mean_imbalance_n);
  // The same products reach the robot, but for those whose fixed grasp the
  // planner finds infeasible: the search finds a feasible one for some.
  EXPECT_EQ(searched.rejected_size, fixed.rejected_size);
  EXPECT_LE(searched.rejected_infeasible, fixed.rejected_infeasible);
}

TEST(FoodBatch, AtTheFailureRateTheSevenPercentLimitKeepsTheAdaptiveGraspRejectsFewer) {
  // The 7% limit is there to keep the picked products' failures at the
  // paper's 0.6% or below. On burgers 10% narrow the fixed vector needs it
  // and rejects nearly all; the adaptive grasp keeps the picked at or below
  // that with its recipe's 12% limit, and rejects a small share.
  const FoodBatchResult fixed = batch(burgers(0.07), 1, -0.10);
  const Recipe shipped = *pickcell::food::food_recipe("burger-belt-adaptive");
  const FoodBatchResult searched = batch(shipped.food, 1, -0.10);
  print("-10%, fixed, limit 7%", fixed);
  print("-10%, adaptive, limit 12%", searched);
  EXPECT_LE(fixed.failure_rate(), 0.006);
  EXPECT_LE(searched.failure_rate(), 0.006);
  EXPECT_GT(fixed.rejected(), 1500);
  EXPECT_LT(searched.rejected(), fixed.rejected() / 4);
  EXPECT_GT(searched.held, 5 * fixed.held);
}

}  // namespace
}  // namespace pickcell::sim::food

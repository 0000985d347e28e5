// The food paper's calibration batches on the simulated cell (§4): seeded,
// counted apart (rejected, missed, picked), and the picked products' outcome
// from the transition's mechanism alone. The paper's failure rates are
// printed by `pickcell sim`; README says how far the model is from them.

#include "pickcell/drivers/sim/food/food_batch.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <map>

#include "pickcell/core/errors.hpp"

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
  EXPECT_EQ(fates[FoodFate::kRejectedRisk], run.summary.rejected_risk);
  EXPECT_EQ(fates[FoodFate::kMissed], run.summary.missed);
  EXPECT_EQ(run_food_batch(p, {600, 8, {}, {}}).held, run.summary.held);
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

TEST(FoodBatch, TheAdaptiveGraspIsRefusedUntilItIsBuilt) {
  FoodCellParams p = burgers(0.07);
  p.grasp = pickcell::food::GraspMode::kAdaptive;
  EXPECT_THROW(run_food_batch(p, {10, 1, {}, {}}), InvalidInput);
}

}  // namespace
}  // namespace pickcell::sim::food

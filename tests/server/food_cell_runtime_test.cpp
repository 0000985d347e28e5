// The food cell's runtime without HTTP: a shipped food recipe runs on the
// simulated cell, its picked products land in the store as food trials
// equal to the sim's record of the same seeded block, and the rejected and
// missed products are counted, also after a restart.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <chrono>
#include <fstream>
#include <limits>
#include <thread>

#include "cell_runtime_probe.hpp"
#include "cli_run.hpp"
#include "pickcell/core/errors.hpp"
#include "pickcell/core/food/food_recipes.hpp"
#include "pickcell/db/trial_store.hpp"
#include "pickcell/drivers/device_settings.hpp"
#include "pickcell/server/api/cell_snapshot.hpp"
#include "pickcell/server/cell/cell_runtime.hpp"
#include "pickcell/server/cell/food_trial_source.hpp"
#include "temp_dir_test.hpp"

namespace pickcell {
namespace {

using sim::food::FoodFate;
using ::testing::HasSubstr;

class FoodCellRuntime : public test::TempDirTest {
 protected:
  server::CellRuntimeOptions options() {
    server::CellRuntimeOptions o;
    o.db = file("cell.db");
    o.speed = 0.0;
    o.seed = 11;
    o.tool = Tool::kThreeFinger;
    o.station = StationKind::kBelt;
    return o;
  }
  static bool wait_for(server::CellRuntime& cell, PackmlState state, double timeout_s = 60) {
    return test::cell_reaches(cell, state, timeout_s);
  }
  /// The sim's record of the cell's first block, as the source draws it.
  /// (Block 0's products are numbered from 0 by the cell too.)
  sim::food::FoodBatchRun first_block(const Recipe& recipe) {
    BoundedQueue<server::StreamEvent> events(16);
    server::FoodTrialSource source(options().seed, 0.0, events, nullptr, nullptr);
    return sim::food::run_food_batch_trials(recipe.food, source.batch_options(0));
  }
};

TEST_F(FoodCellRuntime, PickedProductsAreTrialsEqualToTheSimsRecord) {
  // Burgers spread 6% per axis and no size limit: the narrow ones slip out
  // (standard ones fail under one in a thousand, too rare to see here).
  Recipe recipe = *food::food_recipe("burger-belt-one");
  recipe.food.size_sd = 0.06;
  recipe.food.reject_size_deviation = 0.0;
  const sim::food::FoodBatchRun expected = first_block(recipe);
  constexpr int kTrials = 60;
  // The products the cell passes on its way to 60 trials, from the sim's record.
  std::vector<const sim::food::FoodTrial*> picked;
  long rejected_size = 0, rejected_infeasible = 0, rejected_risk = 0, missed = 0, held = 0;
  for (const auto& t : expected.trials) {
    if (static_cast<int>(picked.size()) == kTrials) break;
    if (t.fate == FoodFate::kPicked) {
      picked.push_back(&t);
      held += t.presence();
    }
    rejected_size += t.fate == FoodFate::kRejectedSize;
    rejected_infeasible += t.fate == FoodFate::kRejectedInfeasible;
    rejected_risk += t.fate == FoodFate::kRejectedRisk;
    missed += t.fate == FoodFate::kMissed;
  }
  ASSERT_EQ(static_cast<int>(picked.size()), kTrials);
  // The seed gives both outcomes and at least one product not picked, or
  // the counts below could not fail.
  ASSERT_GT(held, 0);
  ASSERT_LT(held, kTrials);
  ASSERT_GT(rejected_size + rejected_risk + missed, 0);

  {
    server::CellRuntime cell(options());
    cell.start_cycle(1, 1, recipe, kTrials);
    ASSERT_TRUE(wait_for(cell, PackmlState::kComplete));
    cell.shutdown(2.0);
    EXPECT_EQ(cell.counters().trials, kTrials);
    EXPECT_EQ(server::cell_snapshot(cell.view())["kind"], "food");
    // The console's latest frame: the camera's grey image, thresholded.
    const auto frame = cell.food_live()->latest();
    ASSERT_TRUE(frame);
    EXPECT_EQ(frame->grey.type(), CV_8UC1);
    EXPECT_FALSE(frame->vision_failed);
    EXPECT_GT(cell.food_live()->products_per_min(), 0.0);
    std::size_t food_events = 0;
    for (const server::StreamEvent& e : cell.events().drain()) food_events += e.topic == "food";
    EXPECT_GT(food_events, 0u);
  }

  db::TrialStore store(file("cell.db"));
  const db::FoodCounts counts = store.food_counts();
  EXPECT_EQ(counts.trials, kTrials);
  EXPECT_EQ(counts.held, held);
  EXPECT_EQ(counts.failed, kTrials - held);
  EXPECT_EQ(counts.rejected_size, rejected_size);
  EXPECT_EQ(counts.rejected_infeasible, rejected_infeasible);
  EXPECT_EQ(counts.rejected_risk, rejected_risk);
  EXPECT_EQ(counts.missed, missed);

  int with_bounds = 0;
  const db::TrialPage page = store.list_trials({}, std::nullopt, 1000);
  ASSERT_EQ(page.trials.size(), static_cast<std::size_t>(kTrials));
  for (const db::TrialSummary& summary : page.trials) {
    EXPECT_EQ(summary.kind, "food");
    const auto detail = store.trial(summary.id);
    ASSERT_TRUE(detail && detail->food);
    const FoodTrialRecord& f = *detail->food;
    const sim::food::FoodTrial& sim = *picked.at(static_cast<std::size_t>(summary.trial_index));
    EXPECT_EQ(f.product_index, sim.index);
    EXPECT_EQ(f.product, "burger");
    EXPECT_EQ(summary.outcome, sim.presence() ? "S" : "FL") << summary.reason;
    EXPECT_EQ(f.presence, sim.presence());
    EXPECT_DOUBLE_EQ(f.size_deviation, sim.size_deviation);
    EXPECT_DOUBLE_EQ(f.inertia.origin_m.x(), sim.inertia_measured.origin.x());
    EXPECT_DOUBLE_EQ(f.inertia.origin_m.y(), sim.inertia_measured.origin.y());
    EXPECT_DOUBLE_EQ(f.inertia.angle_rad, sim.inertia_measured.angle_rad);
    EXPECT_DOUBLE_EQ(f.grasp_planned.angle_rad, sim.grasp_planned.angle_rad);
    EXPECT_DOUBLE_EQ(f.grasp_executed.origin_m.x(), sim.grasp_executed.origin.x());
    EXPECT_DOUBLE_EQ(f.force_n.x(), sim.transition.grasp.force_n.x());
    EXPECT_DOUBLE_EQ(f.force_n.y(), sim.transition.grasp.force_n.y());
    EXPECT_DOUBLE_EQ(f.moment_nm, sim.transition.grasp.moment_nm);
    EXPECT_DOUBLE_EQ(f.risk_index, sim.transition.grasp.risk_index);
    EXPECT_EQ(f.transition_end, sim::food::to_string(sim.transition.end));
    for (std::size_t k = 0; k < 3; ++k)
      EXPECT_DOUBLE_EQ(f.fingers[k].d_r_m, sim.transition.grasp.fingers[k].d_r_m);
    // A trial whose frame was rendered (the first product's always is) keeps its bounds.
    EXPECT_EQ(f.threshold_lower.has_value(), f.threshold_upper.has_value());
    if (f.threshold_lower) {
      ++with_bounds;
      EXPECT_LT(*f.threshold_lower, *f.threshold_upper);
    }
  }
  EXPECT_GE(with_bounds, 1);
}

// A cell nobody watches (sim-plant's) renders no frame, so no trial carries
// the finder's bounds.
TEST_F(FoodCellRuntime, AnInfiniteFramePeriodRendersNoFrame) {
  const Recipe recipe = *food::food_recipe("burger-belt-one");
  constexpr int kTrials = 8;
  server::CellRuntimeOptions o = options();
  // About 0.1 s of wall time per product: the default period would render
  // several frames over the run.
  o.speed = 20.0;
  o.food_frame_period_s = std::numeric_limits<double>::infinity();
  {
    server::CellRuntime cell(o);
    cell.start_cycle(1, 1, recipe, kTrials);
    ASSERT_TRUE(wait_for(cell, PackmlState::kComplete));
    cell.shutdown(2.0);
    EXPECT_FALSE(cell.food_live()->latest());
  }
  db::TrialStore store(file("cell.db"));
  const db::TrialPage page = store.list_trials({}, std::nullopt, 1000);
  ASSERT_EQ(page.trials.size(), static_cast<std::size_t>(kTrials));
  for (const db::TrialSummary& summary : page.trials) {
    const auto detail = store.trial(summary.id, db::TrialTraces::kSkip);
    ASSERT_TRUE(detail && detail->food);
    EXPECT_FALSE(detail->food->threshold_lower.has_value()) << "trial " << summary.id;
  }
}

TEST_F(FoodCellRuntime, TheCountsAndTheProductStreamSurviveARestart) {
  const Recipe recipe = *food::food_recipe("burger-belt-one");
  long unpicked_first = 0;
  {
    server::CellRuntime cell(options());
    cell.start_cycle(1, 1, recipe, 20);
    ASSERT_TRUE(wait_for(cell, PackmlState::kComplete));
    cell.shutdown(2.0);
    db::TrialStore store(file("cell.db"));
    const db::FoodCounts c = store.food_counts();
    unpicked_first = c.rejected() + c.missed;
  }
  server::CellRuntime cell(options());
  cell.start_cycle(1, 1, recipe, 20);
  ASSERT_TRUE(wait_for(cell, PackmlState::kComplete));
  cell.shutdown(2.0);
  db::TrialStore store(file("cell.db"));
  const db::FoodCounts c = store.food_counts();
  EXPECT_EQ(c.trials, 40);
  // The second run's products are the same seeded block again: twice the count.
  EXPECT_EQ(c.rejected() + c.missed, 2 * unpicked_first);
}

TEST_F(FoodCellRuntime, AFoodCellWithARealDeviceIsRefusedAtStart) {
  auto o = options();
  drivers::DeviceSettings devices;
  devices.kinds["robot"] = "ur";
  devices.robot = drivers::ur::UrArmConfig{};
  o.devices = std::make_shared<const drivers::DeviceSettings>(devices);
  try {
    server::CellRuntime cell(o);
    FAIL() << "a food cell started with a real robot";
  } catch (const InvalidInput& e) {
    EXPECT_THAT(e.what(), HasSubstr("simulated cell only"));
  }
}

TEST_F(FoodCellRuntime, ServeStopsAtStartForAFoodCellOnARealDevice) {
  const nlohmann::json config = {{"cell", {{"tool", "three_finger"}, {"station", "belt"}}},
                                 {"db", file("serve.db").string()},
                                 {"port", 0},
                                 {"drivers", {{"robot", {{"kind", "ur"}, {"host", "127.0.0.1"}}}}}};
  std::ofstream(file("food.json")) << config.dump();
  const auto run = test::run_cli("serve --config " + file("food.json").string(), "timeout 60 ");
  EXPECT_EQ(run.exit_code, 2) << run.output;
  EXPECT_THAT(run.output, HasSubstr("simulated cell only"));
}

TEST_F(FoodCellRuntime, TheAdaptiveRecipeRunsAndStoresTheGraspItSearched) {
  const Recipe recipe = *food::food_recipe("burger-belt-adaptive");
  ASSERT_EQ(recipe.food.grasp, food::GraspMode::kAdaptive);
  const sim::food::FoodBatchRun expected = first_block(recipe);
  constexpr int kTrials = 20;
  std::vector<const sim::food::FoodTrial*> picked;
  for (const auto& t : expected.trials)
    if (t.fate == FoodFate::kPicked && static_cast<int>(picked.size()) < kTrials)
      picked.push_back(&t);
  ASSERT_EQ(static_cast<int>(picked.size()), kTrials);
  {
    server::CellRuntime cell(options());
    cell.start_cycle(1, 1, recipe, kTrials);
    ASSERT_TRUE(wait_for(cell, PackmlState::kComplete));
    cell.shutdown(2.0);
    EXPECT_EQ(cell.counters().trials, kTrials);
  }
  db::TrialStore store(file("cell.db"));
  const db::TrialPage page = store.list_trials({}, std::nullopt, 1000);
  ASSERT_EQ(page.trials.size(), static_cast<std::size_t>(kTrials));
  int moved = 0;
  for (const db::TrialSummary& summary : page.trials) {
    const auto detail = store.trial(summary.id);
    ASSERT_TRUE(detail && detail->food);
    const sim::food::FoodTrial& sim = *picked.at(static_cast<std::size_t>(summary.trial_index));
    // The executed grasp is the searched one, not eq. 1's vector carried along the belt.
    EXPECT_DOUBLE_EQ(detail->food->grasp_executed.origin_m.y(), sim.grasp_executed.origin.y());
    EXPECT_DOUBLE_EQ(detail->food->grasp_executed.angle_rad, sim.grasp_executed.angle_rad);
    moved += sim.adaptive_offset_m.norm() > 1e-6 || std::abs(sim.adaptive_turn_rad) > 1e-6;
  }
  // The search moved at least some grasps off the fixed vector, or the
  // comparison above could not tell the two apart.
  EXPECT_GT(moved, 0);
}

}  // namespace
}  // namespace pickcell

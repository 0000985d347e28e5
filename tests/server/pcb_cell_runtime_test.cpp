// The PCB cell's runtime without HTTP: a smart-cup recipe built in code runs
// its trials through record_pcb_trial into the writer, and the live chamber
// samples wait in a bounded queue that nobody has to read.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <chrono>
#include <set>
#include <thread>

#include "cell_runtime_probe.hpp"
#include "pickcell/core/errors.hpp"
#include "pickcell/core/recipe_library.hpp"
#include "pickcell/server/api/cell_snapshot.hpp"
#include "pickcell/server/cell/cell_runtime.hpp"
#include "temp_dir_test.hpp"

namespace pickcell {
namespace {

using ::testing::HasSubstr;

Recipe smart_cup_recipe(StationKind station) {
  Recipe recipe;
  recipe.name = "l2-code";
  recipe.product = ProductKind::kPcbRaw;
  recipe.tool = Tool::kSmartCup;
  recipe.station = station;
  recipe.smart_cup.station =
      station == StationKind::kBelt ? pcb::Station::kBelt : pcb::Station::kTable;
  return recipe;
}

class PcbCellRuntime : public test::TempDirTest {
 protected:
  server::CellRuntimeOptions options(std::size_t live_chambers = 4096) {
    server::CellRuntimeOptions o;
    o.db = file("cell.db");
    o.speed = 0.0;
    o.seed = 7;
    o.live_chambers = live_chambers;
    o.tool = Tool::kSmartCup;
    o.station = StationKind::kTable;
    return o;
  }
  static bool wait_for(server::CellRuntime& cell, PackmlState state, double timeout_s = 60) {
    return test::cell_reaches(cell, state, timeout_s);
  }
};

TEST_F(PcbCellRuntime, RefusesRecipesOfAnotherToolOrStation) {
  server::CellRuntime cell(options());
  Recipe meat;  // the default recipe: piston cups over a meat box
  try {
    cell.select_recipe(1, 1, meat);
    FAIL() << "a meat recipe was selected on a PCB cell";
  } catch (const StateError& e) {
    EXPECT_THAT(e.what(), HasSubstr(meat.name + " is for a piston_cups over a meat_box"));
    EXPECT_THAT(e.what(), HasSubstr("this cell is a smart_cup over a table"));
  }
  EXPECT_THROW(cell.start_cycle(1, 1, smart_cup_recipe(StationKind::kBelt), 1), StateError);
  EXPECT_EQ(cell.state(), PackmlState::kIdle);
  EXPECT_NO_THROW(cell.select_recipe(2, 1, smart_cup_recipe(StationKind::kTable)));
}

TEST_F(PcbCellRuntime, AMismatchedToolAndStationIsASetupError) {
  auto o = options();
  o.station = StationKind::kMeatBox;
  EXPECT_THROW(server::CellRuntime{o}, InvalidInput);
}

TEST_F(PcbCellRuntime, ASlowStreamLosesChamberSamplesNeverTrials) {
  // Nobody drains the 16-sample queue: it keeps the newest, the cell goes on.
  server::CellRuntime cell(options(16));
  cell.start_cycle(1, 1, smart_cup_recipe(StationKind::kTable), 5);
  ASSERT_TRUE(wait_for(cell, PackmlState::kComplete));
  EXPECT_EQ(cell.counters().trials, 5);
  EXPECT_EQ(cell.live_chambers().size(), 16u);
  EXPECT_GT(cell.live_chambers().dropped(), 0u);
  // Each trial's samples are later in cell time than the previous trial's start.
  const auto starts = cell.recent_trial_starts();
  ASSERT_GE(starts.size(), 2u);
  for (std::size_t i = 1; i < starts.size(); ++i) {
    EXPECT_GT(starts[i].start_s, starts[i - 1].start_s);
    EXPECT_EQ(starts[i].trial, starts[i - 1].trial + 1);
  }
  std::size_t attempts = 0, captures = 0;
  for (const server::StreamEvent& e : cell.events().drain()) {
    attempts += e.topic == "attempt";
    captures += e.topic == "capture";
  }
  EXPECT_EQ(captures, 5u);
  EXPECT_GE(attempts, 5u);
  const auto snapshot = server::cell_snapshot(cell.view());
  EXPECT_EQ(snapshot["kind"], "pcb");
  EXPECT_EQ(snapshot["cycle"]["trials_done"], 5);
  EXPECT_EQ(snapshot["cycle"]["end"], "completed");
  // A second cycle numbers on, and its cell time goes on from the first's.
  const double last_start = starts.back().start_s;
  cell.start_cycle(1, 1, smart_cup_recipe(StationKind::kTable), 1);
  ASSERT_TRUE(wait_for(cell, PackmlState::kComplete));
  const auto next = cell.recent_trial_starts().back();
  EXPECT_EQ(next.trial, 5u);
  EXPECT_GT(next.start_s, last_start);
}

TEST_F(PcbCellRuntime, ABeltCellRunsTheShippedBeltRecipeWithItsConveyor) {
  auto o = options();
  o.station = StationKind::kBelt;
  server::CellRuntime cell(o);
  const Recipe recipe = *builtin_recipe("pcb-l2-belt-haptic");
  EXPECT_THROW(cell.start_cycle(1, 1, *builtin_recipe("pcb-l2-table-haptic"), 1), StateError);
  cell.start_cycle(1, 1, recipe, 2);
  ASSERT_TRUE(wait_for(cell, PackmlState::kComplete));
  const auto snapshot = server::cell_snapshot(cell.view());
  EXPECT_EQ(snapshot["station"], "belt");
  EXPECT_EQ(snapshot["recipe"]["strategy"], "haptic");
  EXPECT_EQ(snapshot["cycle"]["trials_done"], 2);
  std::set<std::string> devices;
  for (const auto& d : snapshot["drivers"]) devices.insert(d["device"]);
  EXPECT_TRUE(devices.count("conveyor"));
  EXPECT_TRUE(devices.count("chambers"));
}

TEST_F(PcbCellRuntime, HoldsBetweenTrials) {
  auto o = options();
  o.speed = 20.0;  // paced, so that a hold lands while trials run
  server::CellRuntime cell(o);
  cell.start_cycle(1, 1, smart_cup_recipe(StationKind::kTable), 1000);
  ASSERT_TRUE(wait_for(cell, PackmlState::kExecute));
  cell.command(PackmlCommand::kHold);
  ASSERT_TRUE(wait_for(cell, PackmlState::kHeld));
  const long held_at = server::cell_snapshot(cell.view())["cycle"]["trials_done"];
  std::this_thread::sleep_for(std::chrono::milliseconds(300));  // 6 s of cell time
  EXPECT_EQ(server::cell_snapshot(cell.view())["cycle"]["trials_done"], held_at);
  EXPECT_TRUE(server::cell_snapshot(cell.view())["cycle"]["last_phase"].is_null())
      << "held within a trial";
  cell.command(PackmlCommand::kResume);
  EXPECT_EQ(cell.state(), PackmlState::kExecute);
  cell.command(PackmlCommand::kStop);
  ASSERT_TRUE(wait_for(cell, PackmlState::kStopped));
  EXPECT_EQ(server::cell_snapshot(cell.view())["cycle"]["end"], "stopped");
}

TEST_F(PcbCellRuntime, AbortsWithinATrial) {
  auto o = options();
  o.speed = 1.0;  // a trial lasts seconds: the abort lands inside the first one
  server::CellRuntime cell(o);
  cell.start_cycle(1, 1, smart_cup_recipe(StationKind::kTable), 10);
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(30);
  while (server::cell_snapshot(cell.view())["cycle"]["last_phase"].is_null() &&
         std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  ASSERT_FALSE(server::cell_snapshot(cell.view())["cycle"]["last_phase"].is_null());
  cell.command(PackmlCommand::kAbort);
  ASSERT_TRUE(wait_for(cell, PackmlState::kAborted));
  const auto snapshot = server::cell_snapshot(cell.view());
  EXPECT_EQ(snapshot["cycle"]["end"], "aborted");
  EXPECT_EQ(snapshot["cycle"]["trials_done"], 1);
  // The trial it ended is stored as aborted, not run to its end.
  EXPECT_EQ(snapshot["last_trial"]["end"], "aborted");
  EXPECT_EQ(snapshot["last_trial"]["index"], 0);
}

}  // namespace
}  // namespace pickcell

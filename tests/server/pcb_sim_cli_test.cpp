// `pickcell sim` for smart-cup recipes through the real binary: the counts add
// up, and equal the calibration harness's for the same seeds.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>

#include "cli_run.hpp"
#include "pickcell/core/recipe_library.hpp"
#include "pickcell/drivers/sim/pcb/pcb_trials.hpp"
#include "temp_dir_test.hpp"

namespace pickcell {
namespace {

using json = nlohmann::json;
using ::testing::HasSubstr;

class PcbSimCli : public test::TempDirTest {};

void expect_matches_harness(const std::string& name, int trials, std::uint64_t seed) {
  const auto run = test::run_cli("sim --recipe " + name + " --trials " + std::to_string(trials) +
                                 " --seed " + std::to_string(seed) + " --speed max --json");
  ASSERT_EQ(run.exit_code, 0) << run.output;
  const json out = json::parse(run.output);
  EXPECT_EQ(out["recipe"], name);
  EXPECT_EQ(out["kind"], "pcb");
  EXPECT_EQ(out["trials"], trials);
  EXPECT_EQ(out["seed"], seed);
  const json& o = out["outcomes"];
  const int s = o["S"], fl = o["FL"], fm = o["FM"], fml = o["FML"];
  EXPECT_EQ(s + fl + fm + fml + out["unfinished"].get<int>(), trials);
  int by_jumps = 0;
  for (const auto& [k, n] : out["jumps"].items()) by_jumps += n.get<int>();
  EXPECT_EQ(by_jumps, s);
  EXPECT_LE(out["first_attempt_success"].get<int>(), s);
  EXPECT_GT(out["mean_cycle_s"].get<double>(), 0.0);

  // The harness on the same recipe and seeds.
  const Recipe recipe = *builtin_recipe(name);
  const sim::pcb::PcbTrialStats stats =
      sim::pcb::run_pcb_trials(recipe.smart_cup, sim::pcb::level_of(recipe.product), trials, seed);
  EXPECT_EQ(s, stats.successes) << name;
  EXPECT_EQ(fm, stats.dropped) << name;
  EXPECT_EQ(fml, stats.double_lifts) << name;  // two boards came up (a second one lay on it)
  EXPECT_EQ(fl, trials - stats.successes - stats.dropped - stats.double_lifts) << name;
  EXPECT_EQ(out["first_attempt_success"].get<int>(), stats.first_attempt_successes) << name;
  ASSERT_EQ(out["jumps"].size(), stats.successes_by_jumps.size()) << name;
  for (std::size_t k = 0; k < stats.successes_by_jumps.size(); ++k)
    EXPECT_EQ(out["jumps"][std::to_string(k)].get<int>(), stats.successes_by_jumps[k])
        << name << " jumps " << k;
}

TEST_F(PcbSimCli, CountsAddUpAndEqualTheHarnessOnTheTable) {
  expect_matches_harness("pcb-l2-table-haptic", 80, 1);
}

TEST_F(PcbSimCli, CountsAddUpAndEqualTheHarnessOnTheBelt) {
  expect_matches_harness("pcb-l1-belt-random", 60, 300);
}

TEST_F(PcbSimCli, ARecipeFileRunsAndTheTextTableIsPrinted) {
  const std::string path = file("cup.json").string();
  std::ofstream(path) << R"({"name": "my-cup", "product": "pcb_raw", "tool": "smart_cup",
                             "station": "table", "smart_cup": {"step_m": 0.004}})";
  const auto run = test::run_cli("sim --recipe " + path + " --trials 5 --seed 2");
  EXPECT_EQ(run.exit_code, 0) << run.output;
  EXPECT_THAT(run.output, HasSubstr("my-cup"));
  EXPECT_THAT(run.output, HasSubstr("first attempt"));
}

TEST_F(PcbSimCli, BadInputIsAMessageAndExitTwo) {
  const std::string bad = file("bad.json").string();
  std::ofstream(bad) << R"({"name": "bad", "product": "pcb_raw", "tool": "smart_cup",
                            "station": "table", "smart_cup": {"step_m": 2}})";
  const std::string meat_in_cup = file("mixed.json").string();
  std::ofstream(meat_in_cup) << R"({"name": "mixed", "product": "pcb_raw", "tool": "smart_cup",
                                    "station": "belt", "gripper": {"spacing_m": 0.2}})";
  const std::pair<std::string, std::string> cases[] = {
      {"sim --recipe " + bad + " --trials 2", "smart_cup/step_m"},
      {"sim --recipe " + meat_in_cup + " --trials 2", "gripper"},
      {"sim --recipe pcb-l2-table-haptic --speed warp", "speed"},
      {"sim --recipe pcb-l2-table-haptic --trials 0", "trials"},
      {"sim --recipe pcb-l2-table-haptic --classify", "classify"},
  };
  for (const auto& [args, says] : cases) {
    const auto run = test::run_cli(args);
    EXPECT_EQ(run.exit_code, 2) << args << ": " << run.output;
    EXPECT_THAT(run.output, HasSubstr(says)) << args;
  }
}

}  // namespace
}  // namespace pickcell

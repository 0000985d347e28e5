// `pickcell sim`: run trials on the simulated cell and print the sim's own
// verdicts as the meat paper's Table I.

#include <array>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>

#include "pickcell/core/cycle/cycle_runner.hpp"
#include "pickcell/core/errors.hpp"
#include "pickcell/core/recipe_library.hpp"
#include "pickcell/drivers/sim/sim_rig.hpp"
#include "pickcell/server/cli_commands.hpp"
#include "pickcell/server/recipe_file.hpp"
#include "pickcell/server/server_config.hpp"

namespace pickcell::cli {
namespace {

struct SimOptions {
  std::string recipe = "belly-rolling";
  int trials = 20;
  std::uint64_t seed = 1;
  std::string speed = "max";
  bool json = false;
  bool verbose = false;
};

int run_sim(const SimOptions& options) {
  try {
    const Recipe recipe = load_recipe(options.recipe);
    const double speed = server::parse_speed(options.speed);
    sim::SimRig rig(recipe, options.seed, speed);

    // The sim's verdict on each trial is read as the trial ends.
    struct Tally : CycleObserver {
      sim::SimWorld& world;
      bool verbose;
      std::map<std::string, int> counts{{"S", 0}, {"FL", 0}, {"FM", 0}, {"FML", 0}, {"none", 0}};
      double cycle_time_sum = 0.0;
      int completed = 0;
      Tally(sim::SimWorld& w, bool v) : world(w), verbose(v) {}
      void on_trial(const TrialRecord& record) override {
        const sim::GroundTruth truth = world.ground_truth();
        counts[std::string(sim::to_string(truth.outcome))]++;
        if (record.end == TrialEnd::kCompleted) {
          cycle_time_sum += record.duration_s();
          ++completed;
        }
        if (verbose) {
          std::cerr << "trial " << record.index << ": " << sim::to_string(truth.outcome) << " "
                    << truth.reason << " (" << to_string(record.end) << ")\n";
        }
      }
    } tally(rig.cell.world(), options.verbose);
    CycleRunner runner(rig.cycle, rig.cell.ports().clock);
    runner.run(recipe, options.trials, 0, &tally);
    auto& counts = tally.counts;
    const double cycle_time_sum = tally.cycle_time_sum;
    const int completed = tally.completed;
    const double mean_cycle = completed > 0 ? cycle_time_sum / completed : 0.0;
    if (options.json) {
      nlohmann::json out = {{"recipe", recipe.name},
                            {"trials", options.trials},
                            {"seed", options.seed},
                            {"outcomes",
                             {{"S", counts["S"]},
                              {"FL", counts["FL"]},
                              {"FM", counts["FM"]},
                              {"FML", counts["FML"]}}},
                            {"unfinished", counts["none"]},
                            {"mean_cycle_s", mean_cycle}};
      std::cout << out.dump(2) << "\n";
      return 0;
    }
    const double n = std::max(1, options.trials);
    const int failures = counts["FL"] + counts["FM"] + counts["FML"];
    std::printf("%-20s %6s %14s %14s %14s %14s\n", "recipe", "trials", "total failure", "FL", "FM",
                "FML");
    std::printf("%-20s %6d %6d %6.1f%% %6d %6.1f%% %6d %6.1f%% %6d %6.1f%%\n", recipe.name.c_str(),
                options.trials, failures, 100.0 * failures / n, counts["FL"],
                100.0 * counts["FL"] / n, counts["FM"], 100.0 * counts["FM"] / n, counts["FML"],
                100.0 * counts["FML"] / n);
    std::printf("mean cycle time %.2f s (cell time); ground truth from the simulator\n",
                mean_cycle);
    return 0;
  } catch (const pickcell::Error& e) {
    std::cerr << "pickcell sim: " << e.what() << "\n";
    return kExitBadInput;
  }
}

}  // namespace

CommandRunner add_sim_command(CLI::App& app) {
  auto options = std::make_shared<SimOptions>();
  CLI::App* sim = app.add_subcommand(
      "sim", "Run trials on the simulated cell and print Table I from ground truth");
  sim->add_option("--recipe", options->recipe, "Built-in recipe name or recipe JSON file");
  sim->add_option("--trials", options->trials, "Number of trials")->check(CLI::Range(1, 1000000));
  sim->add_option("--seed", options->seed, "Random seed of the simulated world");
  sim->add_option("--speed", options->speed, "max, or a multiple of real time (1 = real time)");
  sim->add_flag("--json", options->json, "Print one JSON object");
  sim->add_flag("--verbose", options->verbose, "Print each trial's verdict and reason to stderr");
  return [options] { return run_sim(*options); };
}

}  // namespace pickcell::cli

// `pickcell sim`: run trials on the simulated cell and print the sim's own
// verdicts as the meat paper's Table I; with --classify, also what the
// server's classifier makes of each trial's signals, against those verdicts.
// A smart-cup recipe runs the PCB station instead: one board per trial at
// seeds seed, seed+1, ..., counted as the server counts recorded trials. A
// three-finger recipe runs the food belt's batch (food_sim.hpp).

#include <array>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>

#include "food_sim.hpp"
#include "pickcell/core/cycle/cycle_runner.hpp"
#include "pickcell/core/errors.hpp"
#include "pickcell/core/food/food_recipes.hpp"
#include "pickcell/core/meat/trial_classifier.hpp"
#include "pickcell/core/pcb/smart_cup_classifier.hpp"
#include "pickcell/core/recipe_library.hpp"
#include "pickcell/drivers/sim/meat/sim_rig.hpp"
#include "pickcell/drivers/sim/pcb/pcb_trials.hpp"
#include "pickcell/drivers/sim/sim_pacer.hpp"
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
  bool classify = false;
  double width_offset = 0.0;  ///< food: the products' mean width (short axis) off the model's
  std::string grasp;          ///< food: "fixed" or "adaptive" over the recipe's
  double reject_size = -1.0;  ///< food: the size rejection limit over the recipe's
};

/// The smart cup's trials, each recorded as the cell records it and
/// classified as the server classifies it (the record's verdict is the sim's,
/// trial by trial: pcb_record_test).
int run_pcb_sim(const Recipe& recipe, const SimOptions& options, double speed) {
  // Paced through the trial's clock hook; at max speed the pacer never sleeps.
  struct Pacing : sim::pcb::PcbTrialObserver {
    sim::SimPacer pacer;
    explicit Pacing(double speed) : pacer(speed) {}
    bool on_time(double t_s) override {
      pacer.pace(t_s);
      return true;
    }
  } pacing(speed);
  std::map<std::string, int> counts{{"S", 0}, {"FL", 0}, {"FM", 0}, {"FML", 0}, {"aborted", 0}};
  std::map<int, int> jumps;  // successful trials by their jump count
  int first_attempt = 0, completed = 0;
  double cycle_time_sum = 0.0, t_s = 0.0;
  for (int i = 0; i < options.trials; ++i) {
    const TrialRecord record =
        sim::pcb::record_pcb_trial(recipe, options.seed + static_cast<std::uint64_t>(i),
                                   static_cast<std::uint64_t>(i), t_s, &pacing);
    t_s = record.end_s;
    const Classification verdict = pcb::classify_smart_cup_trial(record, recipe.smart_cup);
    counts[std::string(to_string(verdict.outcome))]++;
    if (verdict.outcome == TrialOutcome::kS) jumps[record.smart_cup->jumps]++;
    if (record.smart_cup && record.smart_cup->first_attempt_success) ++first_attempt;
    if (record.end == TrialEnd::kCompleted) {
      cycle_time_sum += record.duration_s();
      ++completed;
    }
    if (options.verbose)
      std::cerr << "trial " << i << " (seed " << options.seed + i
                << "): " << to_string(verdict.outcome) << " " << verdict.reason << "\n";
  }
  const double mean_cycle = completed > 0 ? cycle_time_sum / completed : 0.0;
  const int most_jumps = jumps.empty() ? -1 : jumps.rbegin()->first;
  if (options.json) {
    nlohmann::json by_jumps = nlohmann::json::object();
    for (int k = 0; k <= most_jumps; ++k) by_jumps[std::to_string(k)] = jumps[k];
    const nlohmann::json out = {
        {"recipe", recipe.name},
        {"kind", std::string(to_string(recipe.kind()))},
        {"trials", options.trials},
        {"seed", options.seed},
        {"outcomes",
         {{"S", counts["S"]}, {"FL", counts["FL"]}, {"FM", counts["FM"]}, {"FML", counts["FML"]}}},
        {"unfinished", counts["aborted"]},
        {"first_attempt_success", first_attempt},
        {"jumps", by_jumps},
        {"mean_cycle_s", mean_cycle}};
    std::cout << out.dump(2) << "\n";
    return 0;
  }
  const double n = std::max(1, options.trials);
  std::printf("%-22s %6s %14s %14s %14s %14s %14s\n", "recipe", "trials", "S", "first attempt",
              "FL", "FM", "FML");
  std::printf("%-22s %6d %6d %6.1f%% %6d %6.1f%% %6d %6.1f%% %6d %6.1f%% %6d %6.1f%%\n",
              recipe.name.c_str(), options.trials, counts["S"], 100.0 * counts["S"] / n,
              first_attempt, 100.0 * first_attempt / n, counts["FL"], 100.0 * counts["FL"] / n,
              counts["FM"], 100.0 * counts["FM"] / n, counts["FML"], 100.0 * counts["FML"] / n);
  std::printf("mean cycle time %.2f s (cell time); classified from the recorded trials\n",
              mean_cycle);
  if (most_jumps >= 0) {
    std::printf("success within k jumps:");
    int within = 0;
    for (int k = 0; k <= most_jumps; ++k) {
      within += jumps[k];
      std::printf(" %d: %.1f%%", k, 100.0 * within / n);
    }
    std::printf("\n");
  }
  return 0;
}

int run_sim(const SimOptions& options) {
  try {
    // The food cell's shipped recipes are not built in yet (food_recipes.hpp).
    const auto food = food::food_recipe(options.recipe);
    const Recipe recipe = food ? *food : load_recipe(options.recipe);
    const double speed = server::parse_speed(options.speed);
    if (recipe.kind() == CellKind::kFood) {
      // The food batch is timed on the cell's own clock (the pipeline's
      // schedule), not paced: any --speed runs it at full speed.
      if (options.classify)
        throw InvalidInput(
            "--classify is for meat recipes; a food trial's outcome is its "
            "presence signal",
            "/classify");
      return run_food_sim(
          recipe, FoodSimOptions{options.trials, options.seed, options.json, options.width_offset,
                                 options.grasp, options.reject_size});
    }
    if (options.width_offset != 0.0)
      throw InvalidInput("--width-offset is for food recipes", "/width_offset");
    if (!options.grasp.empty()) throw InvalidInput("--grasp is for food recipes", "/grasp");
    if (options.reject_size >= 0.0)
      throw InvalidInput("--reject-size is for food recipes", "/reject_size");
    if (recipe.kind() == CellKind::kPcb) {
      if (options.classify)
        throw InvalidInput(
            "--classify is for meat recipes; a smart-cup trial is always "
            "classified from its record",
            "/classify");
      return run_pcb_sim(recipe, options, speed);
    }
    sim::SimRig rig(recipe, options.seed, speed);

    // The sim's verdict on each trial is read as the trial ends.
    struct Tally : CycleObserver {
      sim::SimWorld& world;
      bool verbose;
      const SignalThresholds* classify;  ///< null: no classification
      std::map<std::string, int> counts{{"S", 0}, {"FL", 0}, {"FM", 0}, {"FML", 0}, {"none", 0}};
      std::map<std::string, int> fml_causes{{"piece_below", 0}, {"box", 0}};
      std::map<std::string, int> classified{
          {"S", 0}, {"FL", 0}, {"FM", 0}, {"FML", 0}, {"aborted", 0}};
      std::map<std::string, std::map<std::string, int>> confusion;  // truth → classified
      double cycle_time_sum = 0.0;
      int completed = 0;
      /// Trials by the attempts they took, and the successful ones among them.
      std::map<int, int> attempts;
      std::map<int, int> succeeded_after;
      Tally(sim::SimWorld& w, bool v, const SignalThresholds* c)
          : world(w), verbose(v), classify(c) {}
      void on_trial(const TrialRecord& record) override {
        const sim::GroundTruth truth = world.ground_truth();
        const std::string truth_name(sim::to_string(truth.outcome));
        counts[truth_name]++;
        attempts[record.attempts()]++;
        if (truth.outcome == TrialOutcome::kS) succeeded_after[record.attempts()]++;
        if (truth.fml_cause) fml_causes[std::string(sim::to_string(*truth.fml_cause))]++;
        if (classify) {
          // Exactly what the server's trial writer does with a record.
          const std::string verdict(to_string(classify_trial(record, *classify).outcome));
          classified[verdict]++;
          confusion[truth_name][verdict]++;
        }
        if (record.end == TrialEnd::kCompleted) {
          cycle_time_sum += record.duration_s();
          ++completed;
        }
        if (verbose) {
          std::cerr << "trial " << record.index << ": " << sim::to_string(truth.outcome) << " "
                    << truth.reason << " (" << to_string(record.end) << ", attempts "
                    << record.attempts() << ")\n";
          for (const AttemptRecord& a : record.released_attempts)
            std::cerr << "  attempt " << a.attempt << " released: " << a.reason
                      << "; next: " << (a.next_change.empty() ? "a new capture" : a.next_change)
                      << "\n";
        }
      }
    } tally(rig.cell.world(), options.verbose, options.classify ? &recipe.signals : nullptr);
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
      // Trials that ended after 1, 2, 3 ... attempts, and how many of them succeeded.
      nlohmann::json attempts = nlohmann::json::object();
      nlohmann::json succeeded = nlohmann::json::object();
      const int most = std::max(1, recipe.regrasp.max_attempts);
      for (int k = 1; k <= most; ++k) {
        attempts[std::to_string(k)] = tally.attempts[k];
        succeeded[std::to_string(k)] = tally.succeeded_after[k];
      }
      out["attempts"] = attempts;
      out["succeeded_after"] = succeeded;
      out["fml_causes"] = tally.fml_causes;  // what came along in the FMLs
      if (options.classify) {
        out["classified"] = tally.classified;
        out["confusion"] = tally.confusion;
      }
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
    if (recipe.regrasp.max_attempts > 1) {
      std::printf("attempts:");
      int within = 0;
      for (int k = 1; k <= recipe.regrasp.max_attempts; ++k) {
        within += tally.succeeded_after[k];
        std::printf(" %d: %d trials (success within %d: %.1f%%)", k, tally.attempts[k], k,
                    100.0 * within / n);
      }
      std::printf("\n");
    }
    if (options.classify) {
      std::printf("classified from the signals: S %d, FL %d, FM %d, FML %d, aborted %d\n",
                  tally.classified["S"], tally.classified["FL"], tally.classified["FM"],
                  tally.classified["FML"], tally.classified["aborted"]);
      std::printf("%-10s %6s %6s %6s %6s %8s\n", "truth", "S", "FL", "FM", "FML", "aborted");
      for (auto& [truth, row] : tally.confusion) {
        std::printf("%-10s %6d %6d %6d %6d %8d\n", truth.c_str(), row["S"], row["FL"], row["FM"],
                    row["FML"], row["aborted"]);
      }
    }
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
  sim->add_flag("--classify", options->classify,
                "Also classify each trial from its signals, as the server does, and give the "
                "confusion against the simulator's verdicts");
  sim->add_option("--width-offset", options->width_offset,
                  "Food recipes: the products' mean width off the model's, e.g. 0.07 (the "
                  "paper's burgers with a short axis 7% off)")
      ->check(CLI::Range(-0.3, 0.3));
  sim->add_option("--grasp", options->grasp,
                  "Food recipes: fixed (the paper's grasp vector) or adaptive (searched on the "
                  "measured outline), instead of the recipe's")
      ->check(CLI::IsMember({"fixed", "adaptive"}));
  sim->add_option("--reject-size", options->reject_size,
                  "Food recipes: reject products whose measured size is off by more than this "
                  "share instead of the recipe's limit, e.g. 0.07; 0 rejects none")
      ->check(CLI::Range(0.0, 0.5));
  return [options] { return run_sim(*options); };
}

}  // namespace pickcell::cli

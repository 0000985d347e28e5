// `pickcell batch`, `pickcell stats`, `pickcell export` and `pickcell db check`:
// the trial record.

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>

#include "pickcell/core/cycle/cycle_runner.hpp"
#include "pickcell/core/errors.hpp"
#include "pickcell/core/meat/trial_classifier.hpp"
#include "pickcell/core/recipe_library.hpp"
#include "pickcell/db/store_integrity.hpp"
#include "pickcell/db/trial_store.hpp"
#include "pickcell/db/trial_writer.hpp"
#include "pickcell/drivers/sim/meat/sim_rig.hpp"
#include "pickcell/server/api/api.hpp"
#include "pickcell/server/cli_commands.hpp"
#include "pickcell/server/recipe_file.hpp"

namespace pickcell::cli {
namespace {

struct BatchOptions {
  std::string recipe;
  int trials = 10;
  std::string db;
  std::uint64_t seed = 1;
};

int run_batch(const BatchOptions& options) {
  try {
    const Recipe recipe = load_recipe(options.recipe);
    db::TrialWriter writer(options.db);
    sim::SimRig rig(recipe, options.seed);
    CycleRunner runner(rig.cycle, rig.cell.ports().clock);
    writer.begin_cycle(recipe, options.trials);
    const CycleSummary summary = runner.run(recipe, options.trials, 0, &writer);
    writer.end_cycle(std::string(to_string(summary.end)));
    writer.flush();
    if (writer.write_errors() > 0) {
      throw IoError(std::to_string(writer.write_errors()) +
                    " writes failed; the last: " + writer.last_error());
    }
    std::cout << "logged " << writer.written() << " trials of " << recipe.name << " to "
              << options.db << "\n";
    return 0;
  } catch (const pickcell::Error& e) {
    std::cerr << "pickcell batch: " << e.what() << "\n";
    return kExitBadInput;
  }
}

struct StatsOptions {
  std::string db;
  std::string group_by = "strategy";
  std::string kind;  ///< empty: every cell kind
  bool json = false;
};

int run_stats(const StatsOptions& options) {
  try {
    if (!std::filesystem::exists(options.db)) throw IoError(options.db + ": no such database");
    const db::StatsGroup group = db::stats_group_from_string(options.group_by);
    db::TrialStore store(options.db);
    const auto rows = store.stats(group, "", "", options.kind);
    if (options.json) {
      std::cout << server::stats_json(rows, options.group_by).dump(2) << "\n";
      return 0;
    }
    std::printf("%-20s %-5s %6s  %-22s %-22s %-22s %-22s\n", options.group_by.c_str(), "kind",
                "trials", "total failure", "FL", "FM", "FML");
    auto cell = [](long n, const db::RateInterval& i) {
      char text[64];
      std::snprintf(text, sizeof text, "%4ld %5.1f%% [%4.1f-%4.1f]", n, 100 * i.rate, 100 * i.low,
                    100 * i.high);
      return std::string(text);
    };
    for (const auto& r : rows) {
      std::printf("%-20s %-5s %6ld  %-22s %-22s %-22s %-22s\n", r.group.c_str(), r.kind.c_str(),
                  r.trials, cell(r.fl + r.fm + r.fml, r.failure).c_str(),
                  cell(r.fl, r.fl_rate).c_str(), cell(r.fm, r.fm_rate).c_str(),
                  cell(r.fml, r.fml_rate).c_str());
    }
    // With regrasp: success within 1, 2, 3 ... attempts per group.
    for (const auto& r : rows) {
      if (r.attempts.empty() || r.attempts.rbegin()->first < 2) continue;
      std::printf("%-20s mean attempts %.2f; success within", r.group.c_str(), r.mean_attempts());
      for (const auto& [k, n] : r.attempts) {
        std::printf(" %d: %.1f%% (%ld trials took %d)", k, 100 * r.success_within(k).rate, n, k);
      }
      std::printf("\n");
    }
    std::printf("rates with 95%% Wilson intervals, completed trials only\n");
    return 0;
  } catch (const pickcell::Error& e) {
    std::cerr << "pickcell stats: " << e.what() << "\n";
    return kExitBadInput;
  }
}

struct ExportOptions {
  std::string db;
  std::string csv;
};

int run_export(const ExportOptions& options) {
  try {
    if (!std::filesystem::exists(options.db)) throw IoError(options.db + ": no such database");
    db::TrialStore store(options.db);
    const std::string text = store.export_csv();
    std::ofstream out(options.csv);
    if (!out) throw IoError(options.csv + ": cannot write the CSV file");
    out << text;
    if (!out.flush()) throw IoError(options.csv + ": write failed");
    std::cout << "exported " << store.count_trials() << " trials to " << options.csv << "\n";
    return 0;
  } catch (const pickcell::Error& e) {
    std::cerr << "pickcell export: " << e.what() << "\n";
    return kExitBadInput;
  }
}

struct CheckOptions {
  std::string db;
};

constexpr int kMaxReportedProblems = 100;

int run_db_check(const CheckOptions& options) {
  try {
    const db::IntegrityReport report =
        db::check_integrity(options.db, db::IntegrityDepth::kFull, kMaxReportedProblems);
    if (report.ok()) {
      std::cout << "ok\n";
      return 0;
    }
    std::cout << options.db << ": SQLite integrity_check found "
              << (report.problems.size() >= static_cast<std::size_t>(kMaxReportedProblems)
                      ? "at least "
                      : "")
              << report.problems.size() << " problems (the file was not changed):\n";
    for (const std::string& line : report.problems) std::cout << "  " << line << "\n";
    return kExitBadInput;
  } catch (const pickcell::Error& e) {
    std::cerr << "pickcell db check: " << e.what() << "\n";
    return kExitBadInput;
  }
}

}  // namespace

CommandRunner add_db_command(CLI::App& app) {
  auto options = std::make_shared<CheckOptions>();
  CLI::App* db = app.add_subcommand("db", "Look after the trial database file");
  db->require_subcommand(1);
  CLI::App* check = db->add_subcommand(
      "check",
      "Run SQLite's full integrity_check, read-only: prints ok (exit 0) or the problems "
      "(exit 2)");
  check->add_option("--db", options->db, "SQLite trial database")->required();
  return [options] { return run_db_check(*options); };
}

CommandRunner add_batch_command(CLI::App& app) {
  auto options = std::make_shared<BatchOptions>();
  CLI::App* batch =
      app.add_subcommand("batch", "Run trials on the simulated cell and log them to the database");
  batch->add_option("--recipe", options->recipe, "Built-in recipe name or recipe JSON file")
      ->required();
  batch->add_option("--trials", options->trials, "Number of trials")->check(CLI::Range(1, 1000000));
  batch->add_option("--db", options->db, "SQLite trial database")->required();
  batch->add_option("--seed", options->seed, "Random seed of the simulated world");
  return [options] { return run_batch(*options); };
}

CommandRunner add_stats_command(CLI::App& app) {
  auto options = std::make_shared<StatsOptions>();
  CLI::App* stats =
      app.add_subcommand("stats", "Print the failure-rate table (Table I) from the database");
  stats->add_option("--db", options->db, "SQLite trial database")->required();
  stats->add_option("--group-by", options->group_by, "strategy, recipe, product, day or kind")
      ->check(CLI::IsMember({"strategy", "recipe", "product", "day", "kind"}));
  stats->add_option("--kind", options->kind, "Only the trials of one cell kind: meat, pcb or food")
      ->check(CLI::IsMember({"meat", "pcb", "food"}));
  stats->add_flag("--json", options->json, "Print JSON");
  return [options] { return run_stats(*options); };
}

CommandRunner add_export_command(CLI::App& app) {
  auto options = std::make_shared<ExportOptions>();
  CLI::App* exp = app.add_subcommand("export", "Export the trials as CSV");
  exp->add_option("--db", options->db, "SQLite trial database")->required();
  exp->add_option("--csv", options->csv, "Output CSV file")->required();
  return [options] { return run_export(*options); };
}

}  // namespace pickcell::cli

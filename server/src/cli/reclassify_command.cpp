// `pickcell reclassify`: run the classifier again on stored trials, from their
// stored traces, payload and phases with the thresholds of the recipe version
// each ran, and write what changed in one transaction. Meat trials go to the
// meat classifier; pcb (smart-cup) trials to classify_smart_cup_trial, from
// their attempts, chamber trace and payload.

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <map>
#include <regex>

#include "pickcell/core/errors.hpp"
#include "pickcell/core/meat/trial_classifier.hpp"
#include "pickcell/core/pcb/smart_cup_classifier.hpp"
#include "pickcell/db/trial_store.hpp"
#include "pickcell/server/cli_commands.hpp"

namespace pickcell::cli {
namespace {

struct ReclassifyOptions {
  std::string db;
  std::string from_day;
  std::string to_day;
  std::string recipe;
  bool verbose = false;
  bool dry_run = false;
};

void check_day(const std::string& day, const char* option) {
  static const std::regex kDay(R"(\d{4}-(0[1-9]|1[0-2])-(0[1-9]|[12]\d|3[01]))");
  if (!day.empty() && !std::regex_match(day, kDay)) {
    throw InvalidInput(std::string(option) + " \"" + day + "\" is not a day like 2026-12-14",
                       option);
  }
}

/// A smart-cup trial again, with its recipe version's numbers, as the cell
/// classified it (the station from the recipe, as record_pcb_trial takes it).
Classification classify_pcb(const TrialRecord& record, const Recipe& recipe) {
  pcb::SmartCupParams params = recipe.smart_cup;
  params.station =
      recipe.station == StationKind::kBelt ? pcb::Station::kBelt : pcb::Station::kTable;
  return pcb::classify_smart_cup_trial(record, params);
}

int run_reclassify(const ReclassifyOptions& options) {
  try {
    check_day(options.from_day, "--from");
    check_day(options.to_day, "--to");
    if (!options.from_day.empty() && !options.to_day.empty() && options.to_day < options.from_day)
      throw InvalidInput("--to " + options.to_day + " is before --from " + options.from_day);
    if (!std::filesystem::exists(options.db)) throw IoError(options.db + ": no such database");
    db::TrialStore store(options.db);
    db::TrialSelection selection{options.from_day, options.to_day, options.recipe};
    std::vector<std::int64_t> ids = store.completed_trial_ids(selection);
    const std::vector<std::int64_t> pcb_ids = store.completed_smart_cup_trial_ids(selection);
    ids.insert(ids.end(), pcb_ids.begin(), pcb_ids.end());
    std::sort(ids.begin(), ids.end());

    std::map<std::int64_t, Recipe> recipes;  // by version id
    std::vector<db::Reclassified> changes;
    std::map<std::pair<std::string, std::string>, long> moves;  // (from, to) → trials
    long unchanged = 0, without_payload = 0;
    for (const std::int64_t id : ids) {
      const auto stored = store.trial_signals(id);
      if (!stored) continue;
      const bool pcb = stored->record.kind == CellKind::kPcb;
      // Written before payload traces were stored: FML cannot be judged. A
      // smart-cup trial's S, FL and FM come from its attempts and chambers,
      // so only a stored FML must stay as it was.
      if (!stored->has_payload && (!pcb || stored->outcome == "FML")) {
        ++without_payload;
        continue;
      }
      auto recipe = recipes.find(stored->recipe_version_id);
      if (recipe == recipes.end())
        recipe =
            recipes
                .emplace(stored->recipe_version_id, store.recipe_version(stored->recipe_version_id))
                .first;
      const Classification verdict = pcb ? classify_pcb(stored->record, recipe->second)
                                         : classify_trial(stored->record, recipe->second.signals);
      const std::string to(to_string(verdict.outcome));
      if (to == stored->outcome && verdict.reason == stored->reason) {
        ++unchanged;
        continue;
      }
      if (to != stored->outcome) ++moves[{stored->outcome, to}];
      if (options.verbose) {
        std::printf("trial %lld (%s, %s): %s -> %s: %s\n", static_cast<long long>(id),
                    stored->started_utc.c_str(), stored->recipe.c_str(), stored->outcome.c_str(),
                    to.c_str(), verdict.reason.c_str());
      }
      changes.push_back({id, verdict});
    }
    long outcome_changes = 0;
    for (const auto& [move, n] : moves) outcome_changes += n;
    std::printf(
        "%zu trials read, %ld unchanged, %ld with a new outcome, %ld with a new reason only",
        ids.size(), unchanged, outcome_changes,
        static_cast<long>(changes.size()) - outcome_changes);
    if (without_payload > 0)
      std::printf(", %ld left as they were (stored before payload traces)", without_payload);
    std::printf("\n");
    for (const auto& [move, n] : moves)
      std::printf("  %-7s -> %-7s %6ld\n", move.first.c_str(), move.second.c_str(), n);
    if (options.dry_run) {
      std::printf("dry run: nothing written\n");
      return 0;
    }
    store.write_reclassified(changes);
    std::printf("wrote %zu trials in one transaction\n", changes.size());
    return 0;
  } catch (const pickcell::Error& e) {
    std::cerr << "pickcell reclassify: " << e.what() << "\n";
    return kExitBadInput;
  }
}

}  // namespace

CommandRunner add_reclassify_command(CLI::App& app) {
  auto options = std::make_shared<ReclassifyOptions>();
  CLI::App* sub = app.add_subcommand(
      "reclassify", "Classify stored trials again from their traces and write what changed");
  sub->add_option("--db", options->db, "Trial database")->required();
  sub->add_option("--from", options->from_day, "First UTC day (2026-12-14), inclusive");
  sub->add_option("--to", options->to_day, "Last UTC day, inclusive");
  sub->add_option("--recipe", options->recipe, "Only trials of this recipe name");
  sub->add_flag("--verbose", options->verbose, "Print each changed trial");
  sub->add_flag("--dry-run", options->dry_run, "Report what would change; write nothing");
  return [options] { return run_reclassify(*options); };
}

}  // namespace pickcell::cli

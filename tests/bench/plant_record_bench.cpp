// What a cell's publisher spends on one plant record: a stored meat trial read
// back and made into its JSON document (GET /trials/{id} without traces),
// against the full read with traces in the same process; and a food trial's
// (sim-plant's cells are food cells), read alone and made into its document.

#include <benchmark/benchmark.h>

#include <filesystem>
#include <limits>
#include <stdexcept>

#include "pickcell/core/food/food_recipes.hpp"
#include "pickcell/core/meat/trace_analytics.hpp"
#include "pickcell/core/meat/trial_classifier.hpp"
#include "pickcell/core/recipe_library.hpp"
#include "pickcell/db/trial_store.hpp"
#include "pickcell/drivers/sim/meat/sim_rig.hpp"
#include "pickcell/server/api/api.hpp"
#include "pickcell/server/cell/cell_runtime.hpp"
#include "server/cell_runtime_probe.hpp"

namespace {

using namespace pickcell;
namespace fs = std::filesystem;

/// A store of trials written once per process, and their ids.
struct StoredTrials {
  fs::path path;
  std::vector<std::int64_t> ids;
};

fs::path fresh_store(const char* name) {
  const fs::path path = fs::temp_directory_path() / name;
  for (const char* suffix : {"", "-wal", "-shm"}) fs::remove(path.string() + suffix);
  return path;
}

/// 20 simulated meat trials (seeded).
const StoredTrials& stored_meat() {
  static const StoredTrials s = [] {
    StoredTrials out{fresh_store("pickcell-bench-record.db"), {}};
    db::TrialStore store(out.path);
    const Recipe recipe = *builtin_recipe("belly-flat");
    const auto version = store.save_recipe(recipe);
    const auto cycle = store.start_cycle(version, 20);
    sim::SimRig rig(recipe, 7);
    for (std::uint64_t i = 0; i < 20; ++i) {
      const auto id = store.begin_trial(cycle, version, recipe, i);
      const TrialRecord record = rig.cycle.run_trial(recipe, i);
      store.complete_trial(id, record, classify_trial(record, recipe.signals),
                           analyse_traces(record, recipe.signals));
      out.ids.push_back(id);
    }
    return out;
  }();
  return s;
}

/// 40 food trials as a sim-plant cell writes them (burger-belt-one, seeded).
const StoredTrials& stored_food() {
  static const StoredTrials s = [] {
    StoredTrials out{fresh_store("pickcell-bench-food-record.db"), {}};
    const Recipe recipe = *food::food_recipe("burger-belt-one");
    {
      server::CellRuntimeOptions o;
      o.db = out.path;
      o.speed = 0.0;
      o.seed = 7;
      o.tool = recipe.tool;
      o.station = recipe.station;
      o.food_frame_period_s = std::numeric_limits<double>::infinity();  // as sim-plant's
      server::CellRuntime cell(o);
      if (!test::cell_reaches(cell, PackmlState::kIdle)) throw std::runtime_error("no Idle");
      cell.start_cycle(1, 1, recipe, 40);
      if (!test::cell_reaches(cell, PackmlState::kComplete))
        throw std::runtime_error("the food cycle did not complete");
      cell.shutdown(2.0);
    }
    db::TrialStore store(out.path);
    for (const db::TrialSummary& t : store.list_trials({}, std::nullopt, 1000).trials)
      out.ids.push_back(t.id);
    if (out.ids.empty()) throw std::runtime_error("the food cell stored no trial");
    return out;
  }();
  return s;
}

void run(benchmark::State& state, const StoredTrials& stored, db::TrialTraces traces,
         bool read_only) {
  db::TrialStore store(stored.path);
  std::size_t k = 0, bytes = 0, n = 0;
  for (auto _ : state) {
    const auto detail = store.trial(stored.ids[k++ % stored.ids.size()], traces);
    if (!read_only) {
      const std::string text =
          server::trial_detail_json(*detail, traces == db::TrialTraces::kRead).dump();
      bytes += text.size();
      ++n;
    }
    benchmark::DoNotOptimize(detail);
  }
  if (n) state.counters["bytes"] = static_cast<double>(bytes) / static_cast<double>(n);
}

using db::TrialTraces;
void BM_ReadWithTraces(benchmark::State& s) { run(s, stored_meat(), TrialTraces::kRead, true); }
void BM_ReadWithoutTraces(benchmark::State& s) { run(s, stored_meat(), TrialTraces::kSkip, true); }
void BM_RecordWithTraces(benchmark::State& s) { run(s, stored_meat(), TrialTraces::kRead, false); }
void BM_PlantRecord(benchmark::State& s) { run(s, stored_meat(), TrialTraces::kSkip, false); }
void BM_FoodRead(benchmark::State& s) { run(s, stored_food(), TrialTraces::kSkip, true); }
void BM_FoodPlantRecord(benchmark::State& s) { run(s, stored_food(), TrialTraces::kSkip, false); }
BENCHMARK(BM_ReadWithTraces)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_ReadWithoutTraces)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_RecordWithTraces)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_PlantRecord)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_FoodRead)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_FoodPlantRecord)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();

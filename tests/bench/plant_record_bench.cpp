// What a cell's publisher spends on one plant record: a stored meat trial read
// back and made into its JSON document (GET /trials/{id} without traces),
// against the full read with traces in the same process.

#include <benchmark/benchmark.h>

#include <filesystem>

#include "pickcell/core/meat/trace_analytics.hpp"
#include "pickcell/core/meat/trial_classifier.hpp"
#include "pickcell/core/recipe_library.hpp"
#include "pickcell/db/trial_store.hpp"
#include "pickcell/drivers/sim/meat/sim_rig.hpp"
#include "pickcell/server/api/api.hpp"

namespace {

using namespace pickcell;
namespace fs = std::filesystem;

/// A store of `n` simulated meat trials (seeded), written once per process.
struct StoredTrials {
  fs::path path = fs::temp_directory_path() / "pickcell-bench-record.db";
  std::vector<std::int64_t> ids;
  StoredTrials() {
    for (const char* suffix : {"", "-wal", "-shm"}) fs::remove(path.string() + suffix);
    db::TrialStore store(path);
    const Recipe recipe = *builtin_recipe("belly-flat");
    const auto version = store.save_recipe(recipe);
    const auto cycle = store.start_cycle(version, 20);
    sim::SimRig rig(recipe, 7);
    for (std::uint64_t i = 0; i < 20; ++i) {
      const auto id = store.begin_trial(cycle, version, recipe, i);
      const TrialRecord record = rig.cycle.run_trial(recipe, i);
      store.complete_trial(id, record, classify_trial(record, recipe.signals),
                           analyse_traces(record, recipe.signals));
      ids.push_back(id);
    }
  }
};

StoredTrials& stored() {
  static StoredTrials s;
  return s;
}

void run(benchmark::State& state, db::TrialTraces traces, bool read_only) {
  db::TrialStore store(stored().path);
  std::size_t k = 0, bytes = 0, n = 0;
  for (auto _ : state) {
    const auto detail = store.trial(stored().ids[k++ % stored().ids.size()], traces);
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

void BM_ReadWithTraces(benchmark::State& s) { run(s, db::TrialTraces::kRead, true); }
void BM_ReadWithoutTraces(benchmark::State& s) { run(s, db::TrialTraces::kSkip, true); }
void BM_RecordWithTraces(benchmark::State& s) { run(s, db::TrialTraces::kRead, false); }
void BM_PlantRecord(benchmark::State& s) { run(s, db::TrialTraces::kSkip, false); }
BENCHMARK(BM_ReadWithTraces)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_ReadWithoutTraces)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_RecordWithTraces)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_PlantRecord)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();

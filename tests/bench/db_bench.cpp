// Trial store benchmarks: logging one trial of 3 cups × 5000 samples (target
// ≤ 3 ms, WAL with synchronous FULL), and the failure-rate table over 1,000,000
// trials (target ≤ 200 ms).

#include <SQLiteCpp/Database.h>
#include <SQLiteCpp/Statement.h>
#include <SQLiteCpp/Transaction.h>
#include <benchmark/benchmark.h>

#include <filesystem>

#include "pickcell/core/recipe_library.hpp"
#include "pickcell/db/trial_store.hpp"

namespace {

using namespace pickcell;
namespace fs = std::filesystem;

fs::path fresh(const std::string& name) {
  const fs::path path = fs::temp_directory_path() / name;
  for (const char* suffix : {"", "-wal", "-shm"}) fs::remove(path.string() + suffix);
  return path;
}

TrialRecord big_trial() {
  TrialRecord r;
  r.end = TrialEnd::kCompleted;
  r.phases = {
      {Phase::kAttach, 0, 2}, {Phase::kLift, 2, 4}, {Phase::kMove, 4, 8}, {Phase::kPlace, 8, 10}};
  for (int k = 0; k < 5000; ++k) {
    for (std::uint8_t c = 0; c < 3; ++c)
      r.vacuum.push_back({k * 0.002, c, 60e3f + static_cast<float>(k % 97)});
  }
  r.end_s = 10.0;
  return r;
}

void BM_LogTrial(benchmark::State& state) {
  const fs::path path = fresh("pickcell-bench-log.db");
  db::TrialStore store(path);
  const Recipe recipe = *builtin_recipe("belly-rolling");
  const auto version = store.save_recipe(recipe);
  const auto cycle = store.start_cycle(version, 1000000);
  const TrialRecord record = big_trial();
  Classification verdict;
  const TrialAnalytics analytics{};
  std::uint64_t index = 0;
  for (auto _ : state) {
    const auto id = store.begin_trial(cycle, version, recipe, index++);
    store.complete_trial(id, record, verdict, analytics);
  }
}
BENCHMARK(BM_LogTrial)->Unit(benchmark::kMillisecond);

void BM_Stats(benchmark::State& state) {
  const fs::path path = fresh("pickcell-bench-stats.db");
  {
    db::TrialStore store(path);
    const Recipe recipe = *builtin_recipe("belly-rolling");
    const auto version = store.save_recipe(recipe);
    SQLite::Database raw(path.string(), SQLite::OPEN_READWRITE);
    SQLite::Transaction transaction(raw);
    SQLite::Statement insert(
        raw,
        "INSERT INTO trials (recipe_version_id, trial_index, recipe_name, strategy, product, "
        "started_utc, state, outcome) VALUES (?, ?, ?, ?, 'belly', ?, 'completed', ?)");
    const char* outcomes[] = {"S", "S", "S", "FL", "S", "FM", "S", "FML"};
    for (std::int64_t i = 0; i < state.range(0); ++i) {
      insert.bind(1, version);
      insert.bind(2, i);
      insert.bind(3, i % 2 ? "belly-rolling" : "belly-flat");
      insert.bind(4, i % 2 ? "rolling" : "flat");
      insert.bind(5, "2026-12-14T12:00:00.000Z");
      insert.bind(6, outcomes[i % 8]);
      insert.exec();
      insert.reset();
    }
    transaction.commit();
  }
  db::TrialStore store(path);
  store.rebuild_outcome_counts();
  for (auto _ : state) benchmark::DoNotOptimize(store.stats(db::StatsGroup::kStrategy));
}
BENCHMARK(BM_Stats)->Arg(10000)->Arg(1000000)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();

// Grasp planner benchmarks: flat grasp and rolling lift at 10k, 100k and 300k
// points, the rolling lift with both edge models in the same run, and the flat
// grasp's baseline (non-AVX2) copy. After the table it prints the ratios.

#include <benchmark/benchmark.h>

#include <cstdio>
#include <map>

#include "pickcell/core/flat_grasp.hpp"
#include "pickcell/core/rolling_lift.hpp"
#include "pickcell/core/vector_code.hpp"
#include "pickcell/drivers/sim/synthetic_cloud.hpp"

namespace {

using namespace pickcell;

const Points& belly(std::size_t points) {
  static std::map<std::size_t, Points> cache;
  auto [it, inserted] = cache.try_emplace(points);
  if (inserted) {
    sim::SyntheticCloudOptions options;
    options.points = points;
    options.seed = 7;
    it->second = sim::generate_synthetic_cloud(options);
  }
  return it->second;
}

void BM_FlatGrasp(benchmark::State& state) {
  const Points& cloud = belly(static_cast<std::size_t>(state.range(0)));
  const Recipe recipe;
  for (auto _ : state) benchmark::DoNotOptimize(plan_flat_grasp(cloud, recipe));
  state.SetItemsProcessed(state.iterations() * state.range(0));
}

/// The same with the baseline (non-AVX2) copy of the per-point loops, which
/// machines without AVX2 run.
void BM_FlatGrasp_baseline(benchmark::State& state) {
  force_baseline_vector_code(true);
  BM_FlatGrasp(state);
  force_baseline_vector_code(false);
}

template <typename Model>
void BM_RollingLift(benchmark::State& state) {
  const Points& cloud = belly(static_cast<std::size_t>(state.range(0)));
  const Recipe recipe;
  const Model model;
  for (auto _ : state) benchmark::DoNotOptimize(plan_rolling_lift(cloud, recipe, model));
  state.SetItemsProcessed(state.iterations() * state.range(0));
}

BENCHMARK(BM_FlatGrasp)->Arg(10000)->Arg(100000)->Arg(300000)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_FlatGrasp_baseline)->Arg(100000)->Unit(benchmark::kMillisecond);
BENCHMARK_TEMPLATE(BM_RollingLift, RasterEdgeModel)
    ->Name("BM_RollingLift_fast")
    ->Arg(10000)
    ->Arg(100000)
    ->Arg(300000)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_TEMPLATE(BM_RollingLift, PclConcaveHullEdgeModel)
    ->Name("BM_RollingLift_pcl")
    ->Arg(10000)
    ->Arg(100000)
    ->Arg(300000)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(3);

/// Prints the table as usual and keeps each run's time for the ratios.
class RatioReporter : public benchmark::ConsoleReporter {
 public:
  void ReportRuns(const std::vector<Run>& runs) override {
    ConsoleReporter::ReportRuns(runs);
    for (const Run& run : runs) seconds_[run.benchmark_name()] = run.GetAdjustedRealTime();
  }
  void print_ratios() const {
    const auto best = seconds_.find("BM_FlatGrasp/100000");
    const auto baseline = seconds_.find("BM_FlatGrasp_baseline/100000");
    if (best != seconds_.end() && baseline != seconds_.end()) {
      std::printf("flat grasp at 100000 points: %s copy %.3f ms, baseline copy %.3f ms (%.1fx)\n",
                  std::string(to_string(active_vector_code())).c_str(), best->second,
                  baseline->second, baseline->second / best->second);
    }
    for (const char* size : {"10000", "100000", "300000"}) {
      const auto fast = seconds_.find(std::string("BM_RollingLift_fast/") + size);
      const auto pcl = seconds_.find(std::string("BM_RollingLift_pcl/") + size + "/iterations:3");
      if (fast == seconds_.end() || pcl == seconds_.end()) continue;
      std::printf(
          "rolling lift at %s points: fast edge model %.3f ms, pcl::ConcaveHull %.1f ms, "
          "%.0fx faster\n",
          size, fast->second, pcl->second, pcl->second / fast->second);
    }
  }

 private:
  std::map<std::string, double> seconds_;
};

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  RatioReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  reporter.print_ratios();
  benchmark::Shutdown();
  return 0;
}

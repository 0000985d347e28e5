// Prints the calibration table against the PCB paper's Figs. 9-10:
//   build/release/tests/pcb_calibration [trials] [seed]
// first attempt / final success per level, station and jump direction, plus
// the two beyond-the-paper variants and success within k jumps; FML (two
// boards came up) with the number of scenes that had a second board; then,
// over the same trials as the cell records them, how the classifier's FML
// calls compare with the sim's.
//   build/release/tests/pcb_calibration density
// prints one board's mass per plan area over 2000 boards of each level (what
// board_areal_density_kg_per_m2 is set from).

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "pcb_configs.hpp"
#include "pickcell/core/pcb/smart_cup_classifier.hpp"

namespace {

using namespace pickcell::sim::pcb;

void print_density() {
  for (const BoardLevel level : {BoardLevel::kBaseplate, BoardLevel::kRaw}) {
    double sum = 0.0, sq = 0.0, lo = 1e9, hi = 0.0;
    const int n = 2000;
    for (int i = 0; i < n; ++i) {
      const PcbBoard b = generate_board(level, 50000 + static_cast<std::uint64_t>(i));
      const double d = b.mass_kg / std::abs(pickcell::signed_area(b.outline_m));
      sum += d;
      sq += d * d;
      lo = std::min(lo, d);
      hi = std::max(hi, d);
    }
    const double mean = sum / n;
    std::printf("level %d: %.3f kg/m2 mean, sd %.3f, %.3f..%.3f\n", static_cast<int>(level), mean,
                std::sqrt(sq / n - mean * mean), lo, hi);
  }
}

}  // namespace

int main(int argc, char** argv) {
  if (argc > 1 && std::strcmp(argv[1], "density") == 0) {
    print_density();
    return 0;
  }
  const int n = argc > 1 ? std::atoi(argv[1]) : 400;
  const std::uint64_t seed = argc > 2 ? std::strtoull(argv[2], nullptr, 10) : 1000;
  std::printf("%-22s %7s %7s %7s %5s %5s %7s  within k jumps (0..6)\n", "config", "first%",
              "final%", "paper%", "FM", "FML", "stacked");
  for (const PcbConfig& c : pcb_configs()) {
    const auto t0 = std::chrono::steady_clock::now();
    const PcbTrialStats s = run_pcb_trials(c.params, c.level, n, seed);
    const double wall =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::printf("%-22s %7.1f %7.1f %7.1f %5d %5d %7d ", c.name, 100 * s.first_attempt_rate(),
                100 * s.success_rate(), c.paper_final_pct, s.dropped, s.double_lifts,
                s.stacked_scenes);
    for (int k = 0; k <= 6; ++k) std::printf(" %5.1f", 100 * s.success_within(k));
    std::printf("   (%.2f s)\n", wall);
  }
  // The classifier on the recorded trials: FML called from the payload
  // against the sim's truth (two boards came up), and any other disagreement.
  std::printf("\n%-22s %9s %11s %13s %13s %9s\n", "recorded", "sim FML", "called FML", "FML missed",
              "FML false", "other");
  for (const PcbConfig& c : pcb_configs()) {
    const pickcell::Recipe recipe = shipped_pcb_recipe(c.name);
    int truth = 0, called = 0, missed = 0, wrong = 0, other = 0;
    for (int i = 0; i < n; ++i) {
      const std::uint64_t s = seed + static_cast<std::uint64_t>(i);
      const PcbTrial sim = run_pcb_trial(c.params, c.level, s, scene_for(c.params.station),
                                         timing_for(c.params.station));
      const pickcell::TrialRecord record = record_pcb_trial(recipe, s, s);
      const auto verdict = pickcell::pcb::classify_smart_cup_trial(record, recipe.smart_cup);
      const bool t = sim.outcome == pickcell::TrialOutcome::kFML;
      const bool v = verdict.outcome == pickcell::TrialOutcome::kFML;
      truth += t;
      called += v;
      missed += t && !v;
      wrong += v && !t;
      other += !t && !v && verdict.outcome != sim.outcome;
    }
    std::printf("%-22s %9d %11d %13d %13d %9d\n", c.name, truth, called, missed, wrong, other);
  }
}

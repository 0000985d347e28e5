// Prints the calibration table against the PCB paper's Figs. 9-10:
//   build/release/tests/pcb_calibration [trials] [seed]
// first attempt / final success per level, station and jump direction, plus
// the two beyond-the-paper variants and success within k jumps.

#include <chrono>
#include <cstdio>
#include <cstdlib>

#include "pcb_configs.hpp"

int main(int argc, char** argv) {
  using namespace pickcell::sim::pcb;
  const int n = argc > 1 ? std::atoi(argv[1]) : 400;
  const std::uint64_t seed = argc > 2 ? std::strtoull(argv[2], nullptr, 10) : 1000;
  std::printf("%-22s %7s %7s %7s %5s  within k jumps (0..6)\n", "config", "first%", "final%",
              "paper%", "FM");
  for (const PcbConfig& c : pcb_configs()) {
    const auto t0 = std::chrono::steady_clock::now();
    const PcbTrialStats s = run_pcb_trials(c.params, c.level, n, seed);
    const double wall =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::printf("%-22s %7.1f %7.1f %7.1f %5d ", c.name, 100 * s.first_attempt_rate(),
                100 * s.success_rate(), c.paper_final_pct, s.dropped);
    for (int k = 0; k <= 6; ++k) std::printf(" %5.1f", 100 * s.success_within(k));
    std::printf("   (%.2f s)\n", wall);
  }
}

// RTDE streaming against the fake UR controller on loopback: packages received
// against the count the rate promises over the run, and the jitter of their
// arrival times (|interval - period|, p50 and p99), as the client sees them,
// with a second consumer of the stream (the ur-io vacuum's queue and live-tap
// callback) beside the default one (the arm's payload drain).
//   build/release/tests/bench/rtde_bench [--hz 500] [--seconds 10]
// Loopback and a shared machine: the numbers bound what the client and the
// fake add, not what a real controller's network does.

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <thread>
#include <vector>

#include "fakes/ur/fake_ur_controller.hpp"
#include "pickcell/drivers/ur/rtde_client.hpp"

namespace {

double percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const std::size_t i = std::min(v.size() - 1, static_cast<std::size_t>(p * (v.size() - 1) + 0.5));
  return v[i];
}

}  // namespace

int main(int argc, char** argv) {
  double hz = 500.0;
  double seconds = 10.0;
  for (int i = 1; i + 1 < argc; i += 2) {
    if (std::strcmp(argv[i], "--hz") == 0)
      hz = std::atof(argv[i + 1]);
    else if (std::strcmp(argv[i], "--seconds") == 0)
      seconds = std::atof(argv[i + 1]);
    else {
      std::fprintf(stderr, "usage: rtde_bench [--hz N] [--seconds S]\n");
      return 2;
    }
  }
  if (!(hz > 0.0 && hz <= 500.0) || !(seconds > 0.0 && seconds <= 3600.0)) {
    std::fprintf(stderr, "rtde_bench: --hz in (0, 500], --seconds in (0, 3600]\n");
    return 2;
  }
  using namespace pickcell;
  fakes::FakeUrController fake;
  drivers::ur::RtdeConfig config;
  config.port = fake.rtde_port();
  config.frequency_hz = hz;
  config.queue_capacity = static_cast<std::size_t>(hz * seconds) + 1000;
  drivers::ur::RtdeClient client(config);
  std::atomic<std::uint64_t> tapped{0};
  const auto vacuum = client.add_consumer([&](const drivers::ur::UrState&) { ++tapped; });
  client.connect();
  client.start();
  std::this_thread::sleep_for(std::chrono::duration<double>(seconds));
  const std::uint64_t sent = fake.packages_sent();
  client.pause();
  std::vector<drivers::ur::UrState> states;
  client.drain(states);
  std::vector<drivers::ur::UrState> vacuum_states;
  client.drain(vacuum, vacuum_states);
  if (states.size() < 2 || client.lost()) {
    std::printf("rtde_bench: stream failed (%zu packages, %s)\n", states.size(),
                client.lost_reason().c_str());
    return 1;
  }
  // Count what arrived within the measured window: from the first arrival on,
  // `seconds` long, as the rate promises it.
  const auto t0 = states.front().arrival;
  const auto window = std::chrono::duration_cast<std::chrono::steady_clock::duration>(
      std::chrono::duration<double>(seconds));
  std::vector<double> jitter_us;
  std::vector<double> interval_us;
  std::size_t in_window = 0;
  for (std::size_t i = 0; i < states.size(); ++i) {
    if (states[i].arrival - t0 >= window) break;
    ++in_window;
    if (i == 0) continue;
    const double dt =
        std::chrono::duration<double>(states[i].arrival - states[i - 1].arrival).count();
    interval_us.push_back(dt * 1e6);
    jitter_us.push_back(std::fabs(dt - 1.0 / hz) * 1e6);
  }
  const double expected = std::floor(seconds * hz);
  std::printf("RTDE %.0f Hz for %.1f s against the fake controller (loopback)\n", hz, seconds);
  std::printf(
      "  packages: received %zu in the window, expected %.0f (%.3f%%); sent by the fake %llu,"
      " dropped by the client queue %llu\n",
      in_window, expected, 100.0 * static_cast<double>(in_window) / expected,
      static_cast<unsigned long long>(sent),
      static_cast<unsigned long long>(client.packages_dropped()));
  std::printf(
      "  second consumer (the ur-io vacuum's): %zu packages, dropped %llu, its callback ran %llu "
      "times; the default one: %zu\n",
      vacuum_states.size(), static_cast<unsigned long long>(client.packages_dropped(vacuum)),
      static_cast<unsigned long long>(tapped.load()), states.size());
  std::printf("  interval: p50 %.1f us, p99 %.1f us, max %.1f us (period %.1f us)\n",
              percentile(interval_us, 0.5), percentile(interval_us, 0.99),
              percentile(interval_us, 1.0), 1e6 / hz);
  std::printf("  jitter |interval - period|: p50 %.1f us, p99 %.1f us\n",
              percentile(jitter_us, 0.5), percentile(jitter_us, 0.99));
  return 0;
}

// From a protective stop injected in the fake UR controller, mid-move, to the
// cell runtime's cycle leaving Execute (issue 13's target: 20 ms). The cell
// runs on the UR driver against the fake, with the sim's vacuum and camera.
//   build/release/tests/bench/stop_bench [--runs 5]
// Loopback on a shared machine: what the driver, the cycle and the fake add,
// with RTDE at 500 Hz (a package every 2 ms).

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <memory>
#include <thread>
#include <vector>

#include "fakes/ur/fake_ur_arm_config.hpp"
#include "fakes/ur/fake_ur_controller.hpp"
#include "pickcell/core/errors.hpp"
#include "pickcell/drivers/device_settings.hpp"
#include "pickcell/server/cell/cell_runtime.hpp"

namespace {

using Clock = std::chrono::steady_clock;
using namespace pickcell;

template <typename Pred>
bool wait_until(server::CellRuntime& cell, Pred done, double timeout_s) {
  const auto deadline = Clock::now() + std::chrono::duration<double>(timeout_s);
  while (Clock::now() < deadline) {
    cell.poll();
    if (done()) return true;
    std::this_thread::sleep_for(std::chrono::microseconds(100));
  }
  return false;
}

}  // namespace

int main(int argc, char** argv) {
  int runs = 5;
  for (int i = 1; i + 1 < argc; i += 2) {
    if (std::strcmp(argv[i], "--runs") == 0) {
      runs = std::atoi(argv[i + 1]);
    } else {
      std::fprintf(stderr, "usage: stop_bench [--runs N]\n");
      return 2;
    }
  }
  if (runs < 1 || runs > 100) {
    std::fprintf(stderr, "stop_bench: --runs in [1, 100]\n");
    return 2;
  }
  fakes::FakeUrController fake;
  auto settings = std::make_shared<drivers::DeviceSettings>();
  settings->kinds["robot"] = "ur";
  settings->robot = fakes::arm_config_for(fake, 500.0);
  const std::filesystem::path db =
      std::filesystem::temp_directory_path() / ("stop_bench_" + std::to_string(getpid()) + ".db");
  std::vector<double> latencies_ms;
  {
    server::CellRuntimeOptions options;
    options.db = db;
    options.devices = settings;
    server::CellRuntime cell(options);
    const auto robot_active = [&] {
      const server::CellView view = cell.view();  // outlives the loop
      for (const auto& d : view.drivers)
        if (d["device"] == "robot") return d["state"] == "active";
      return false;
    };
    if (!wait_until(cell, robot_active, 10)) {
      std::fprintf(stderr, "stop_bench: the robot did not become active\n");
      return 1;
    }
    for (int run = 0; run < runs; ++run) {
      // The stop paused the control script; the cell restarts it first.
      if (!wait_until(cell, robot_active, 20)) {
        std::fprintf(stderr, "stop_bench: run %d: the robot did not become active\n", run);
        return 1;
      }
      cell.start_cycle(1, 1, Recipe{}, 1000);
      // Mid-move: the fake's TCP changes between two looks.
      const bool moving = wait_until(
          cell,
          [&] {
            if (cell.state() != PackmlState::kExecute) return false;
            const auto a = fake.tcp_pose();
            std::this_thread::sleep_for(std::chrono::milliseconds(3));
            return fake.tcp_pose() != a;
          },
          60);
      if (!moving) {
        std::fprintf(stderr, "stop_bench: run %d: the arm did not move\n", run);
        return 1;
      }
      const auto t0 = Clock::now();
      fake.inject_protective_stop();
      if (!wait_until(
              cell, [&] { return cell.state() != PackmlState::kExecute; }, 10)) {
        std::fprintf(stderr, "stop_bench: run %d: the cycle stayed in Execute\n", run);
        return 1;
      }
      latencies_ms.push_back(std::chrono::duration<double, std::milli>(Clock::now() - t0).count());
      fake.clear_protective_stop();
      const bool reset = wait_until(
          cell,
          [&] {
            try {
              cell.command(PackmlCommand::kReset);
              return true;
            } catch (const StateError&) {
              return false;
            }
          },
          10);
      if (!reset) {
        std::fprintf(stderr, "stop_bench: run %d: no reset after the stop cleared\n", run);
        return 1;
      }
    }
  }
  std::filesystem::remove(db);
  std::vector<double> sorted = latencies_ms;
  std::sort(sorted.begin(), sorted.end());
  const double p50 = sorted[sorted.size() / 2];
  const double worst = sorted.back();
  std::printf("protective stop -> cycle leaves Execute, %d runs: p50 %.2f ms, max %.2f ms\n", runs,
              p50, worst);
  std::printf("target 20 ms: max/target %.2f (%s)\n", worst / 20.0,
              worst <= 20.0 ? "met" : "MISSED");
  return 0;
}

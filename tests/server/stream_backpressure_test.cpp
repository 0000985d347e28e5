// A WebSocket client that stops reading loses its oldest frames and is told how
// many; it never slows the cell or the other clients.

#include <gtest/gtest.h>

#include "server_fixture.hpp"

namespace pickcell {
namespace {

using json = nlohmann::json;
using test::http::verb;

constexpr double kSpeed = 10.0;

class Backpressure : public test::ServerTest {
 protected:
  double speed() const override { return kSpeed; }
  void adjust(server::ServerConfig& config) const override {
    config.limits.ws_queue_frames = 16;
    config.limits.ws_send_buffer_bytes = 8192;
  }

  struct Run {
    double wall_s = 0.0;
    double cell_s = 0.0;
    int trials = 0;
    int lost_notices = 0;
    /// Wall time per (cell time / speed): 1 when the cell keeps its pace.
    double pace() const { return wall_s / (cell_s / kSpeed); }
  };

  /// Runs a cycle and follows it on `watcher` until the cell is Complete.
  Run run_cycle(test::StreamClient& watcher, int trials) {
    Run run;
    const auto start = std::chrono::steady_clock::now();
    const auto started = as_admin(verb::post, "/api/v1/cycles",
                                  json{{"recipe", "belly-rolling"}, {"trials", trials}}.dump());
    EXPECT_EQ(started.result_int(), 202) << started.body();
    const auto cycle_id = json::parse(started.body())["id"].get<std::int64_t>();
    for (bool complete = false; !complete;) {
      const json frame = watcher.next();
      if (frame["topic"] == "trial") {
        // The cell is Complete only once its trials are stored, so all of them
        // come before that state; a trial of another cycle would skew the pace.
        EXPECT_EQ(frame["cycle_id"], cycle_id);
        ++run.trials;
        run.cell_s += frame["duration_s"].get<double>();
      } else if (frame["topic"] == "lost") {
        ++run.lost_notices;
      } else if (frame["topic"] == "state") {
        complete = frame["state"] == "Complete";
      }
    }
    run.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return run;
  }
};

TEST_F(Backpressure, StalledClientsLoseFramesWithoutSlowingTheCellOrOthers) {
  test::StreamClient watcher(port(), token_for("viewer"));
  watcher.subscribe({"trial", "state"});
  run_cycle(watcher, 1);  // the first cycle also builds the simulated cell
  const Run baseline = run_cycle(watcher, 4);

  std::vector<std::unique_ptr<test::StreamClient>> stalled;
  for (int i = 0; i < 4; ++i) {
    stalled.push_back(std::make_unique<test::StreamClient>(port(), token_for("viewer"), "", 4096));
    stalled.back()->subscribe({"vacuum", "phase", "trial", "state"});
  }
  const Run loaded = run_cycle(watcher, 4);

  EXPECT_EQ(baseline.trials, 4);
  EXPECT_EQ(loaded.trials, 4);
  EXPECT_EQ(loaded.lost_notices, 0) << "the reading client lost frames";
  EXPECT_NEAR(loaded.pace() / baseline.pace(), 1.0, 0.05)
      << "baseline " << baseline.wall_s << " s for " << baseline.cell_s << " s of cell time, "
      << "with stalled clients " << loaded.wall_s << " s for " << loaded.cell_s << " s";

  // A stalled client that reads again is told how many frames it lost.
  json lost = stalled.front()->next_of("lost");
  ASSERT_TRUE(lost.is_object());
  EXPECT_GT(lost["frames"].get<int>(), 0);
  const auto metrics = as_admin(verb::get, "/api/v1/metrics").body();
  EXPECT_EQ(metrics.find("pickcell_dropped_total{queue=\"stream_frames\"} 0\n"), std::string::npos);
}

}  // namespace
}  // namespace pickcell

// What a broker start does to the trials of many cells that connect the
// moment it listens, with two sinks in the share group coming back at the
// same moment: every trial a cell stored reaches a sink (issue 14: nothing
// lost when the broker goes down). The cells reach the broker before the
// sinks subscribe again, so the broker's first PUBACKs say "no matching
// subscribers": those trials must stay in the outboxes (paho C 1.3.12 gave
// the publisher such a PUBACK as a success, and they were lost).

#include <gtest/gtest.h>

#include <algorithm>
#include <mutex>
#include <set>
#include <sstream>

#include "eventually.hpp"
#include "mosquitto_broker.hpp"
#include "pickcell/server/plant/sim_plant.hpp"
#include "pickcell/server/plant_sink/plant_sink.hpp"
#include "postgres_server.hpp"

namespace pickcell {
namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;

class BrokerRestartTest : public ::testing::TestWithParam<bool> {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("pickcell-broker-restart-" + std::to_string(getpid()) +
                                        "-" + std::to_string(test::free_loopback_port()));
    fs::remove_all(dir_);
    postgres_ = std::make_unique<test::PostgresServer>(dir_ / "pg");
    test::BrokerSettings settings;
    settings.persistent = GetParam();
    // Where each message goes: received from a cell, sent to a sink.
    settings.extra = "log_type all\n";
    broker_ = std::make_unique<test::MosquittoBroker>(dir_ / "broker", settings);
  }
  void TearDown() override {
    sinks_.clear();
    broker_.reset();
    postgres_.reset();
    if (!HasFailure()) fs::remove_all(dir_);
  }
  void start_sinks(int n) {
    for (int s = 0; s < n; ++s) {
      plant::SinkOptions o;
      o.mqtt_uri = broker_->uri();
      o.postgres = postgres_->conninfo();
      o.client_id = "sink-" + std::to_string(s);
      o.metrics_port = -1;
      o.backoff_max = 100ms;  // back at once, as the cells
      plant::validate_sink_options(o);
      sinks_.push_back(std::make_unique<plant::PlantSink>(o, [this](const auto& rows) {
        std::lock_guard lock(mutex_);
        for (const auto* r : rows)
          committed_.insert(r->cell.path() + "/" + std::to_string(r->trial_id));
      }));
    }
    ASSERT_TRUE(test::eventually(
        [&] {
          for (const auto& s : sinks_)
            if (!s->stats().broker_connected || !s->stats().database_connected) return false;
          return true;
        },
        30s));
  }
  std::size_t committed() {
    std::lock_guard lock(mutex_);
    return committed_.size();
  }
  bool was_committed(const std::string& key) {
    std::lock_guard lock(mutex_);
    return committed_.count(key) > 0;
  }
  /// The broker's log lines about `topic` and about the sinks' sessions.
  std::string broker_story(const std::string& topic) const {
    std::istringstream log(broker_->log());
    std::ostringstream out;
    for (std::string line; std::getline(log, line);)
      if (line.find("'" + topic + "'") != std::string::npos ||
          line.find("sink-") != std::string::npos)
        out << line << "\n";
    return out.str();
  }

  /// `rounds` times: `cells` sim cells fill their outboxes with `trials`
  /// each while the broker is down, then the broker comes and every cell
  /// sends at once. Every stored trial must be committed by a sink. Returns
  /// the trials lost.
  long restart_rounds(int rounds, int cells, long trials, const std::string& recipe) {
    long lost = 0, stored_total = 0;
    for (int round = 0; round < rounds; ++round) {
      broker_->stop();
      server::SimPlantOptions o;
      o.cells = cells;
      o.mqtt_uri = broker_->uri();
      o.trials_per_cell = trials;
      o.cycle_trials = static_cast<int>(trials);
      o.dir = dir_ / ("cells-" + std::to_string(round));
      o.path_prefix = "s/r" + std::to_string(round) + "/l";
      o.recipe = recipe;
      o.reconnect_max_s = 0.2;  // at the broker the moment it listens
      o.connect_wait_s = 0;
      server::SimPlant plant(o);
      plant.start();
      EXPECT_TRUE(test::eventually([&] { return plant.step(); }, 300s, 10ms));
      std::vector<std::string> keys;
      for (int k = 0; k < cells; ++k)
        for (long id = 1; id <= trials; ++id)
          keys.push_back(plant.cell_path(k) + "/" + std::to_string(id));
      stored_total += static_cast<long>(keys.size());
      broker_->start();
      // All sent (the outboxes empty), then committed within a few seconds, or never.
      EXPECT_TRUE(test::eventually([&] { return plant.outbox_pending() == 0; }, 120s, 20ms));
      test::eventually(
          [&] {
            return std::all_of(keys.begin(), keys.end(),
                               [&](const std::string& k) { return was_committed(k); });
          },
          10s, 20ms);
      plant.stop(1.0, 2.0);
      std::vector<std::string> missing;
      for (const auto& k : keys)
        if (!was_committed(k)) missing.push_back(k);
      lost += static_cast<long>(missing.size());
      if (!missing.empty()) {
        const std::string& k = missing.front();
        const std::string cell = k.substr(0, k.rfind('/'));
        ADD_FAILURE() << "round " << round << ": " << missing.size() << " of " << keys.size()
                      << " stored trials never reached a sink; the first, " << k
                      << ", in the broker's log:\n"
                      << broker_story("pickcell/" + cell + "/trial/" + k.substr(k.rfind('/') + 1));
      }
    }
    std::printf("%d broker starts, %d cells each: %ld trials stored, %ld lost\n", rounds, cells,
                stored_total, lost);
    return lost;
  }

  fs::path dir_;
  std::unique_ptr<test::PostgresServer> postgres_;
  std::unique_ptr<test::MosquittoBroker> broker_;
  std::vector<std::unique_ptr<plant::PlantSink>> sinks_;
  std::mutex mutex_;
  std::set<std::string> committed_;
};

TEST_P(BrokerRestartTest, EveryAcknowledgedTrialReachesASinkAfterABrokerStartWithTwoSinks) {
  start_sinks(2);
  // The food cell's sim is quick (about 0.1 ms a trial): the test is the transport's.
  EXPECT_EQ(restart_rounds(3, 50, 2, "burger-belt-one"), 0);
}

INSTANTIATE_TEST_SUITE_P(Broker, BrokerRestartTest, ::testing::Values(false, true),
                         [](const auto& p) { return p.param ? "Persistent" : "Fresh"; });

}  // namespace
}  // namespace pickcell

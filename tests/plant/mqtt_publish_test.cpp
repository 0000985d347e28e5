// The cell publishing to a real Mosquitto on loopback: every trial once and
// in order, nothing lost over a broker outage, a full outbox's alarm, and
// clear refusals.

#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <set>

#include "cli_run.hpp"
#include "eventually.hpp"
#include "mosquitto_broker.hpp"
#include "mqtt_subscriber.hpp"
#include "pickcell/db/trial_store.hpp"
#include "server/server_fixture.hpp"
#include "test_certificates.hpp"

namespace pickcell {
namespace {

using json = nlohmann::json;
using test::http::verb;
namespace http = test::http;
using namespace std::chrono_literals;

const std::string kPrefix = "pickcell/s1/a1/l1/c7/";

class MqttPublishTest : public test::ServerTest {
 protected:
  /// Lines for mosquitto.conf beyond the fixture's; empty: none.
  virtual std::string broker_conf() const { return ""; }
  virtual bool persistent_broker() const { return false; }
  /// A TLS listener too (its files made in the broker's folder); none by default.
  virtual std::optional<test::BrokerTls> broker_tls() const { return std::nullopt; }
  virtual bool start_broker() const { return true; }
  virtual void adjust_mqtt(json& /*mqtt*/) const {}
  /// Files the broker needs before it starts, in its folder.
  virtual void prepare_broker() const {}
  double speed() const override { return 0.0; }

  void SetUp() override {
    broker_dir_ =
        std::filesystem::temp_directory_path() / ("pickcell-mqtt-" + std::to_string(getpid()) +
                                                  "-" + std::to_string(test::free_loopback_port()));
    std::filesystem::create_directories(broker_dir_);
    prepare_broker();
    test::BrokerSettings settings;
    settings.extra = broker_conf();
    settings.persistent = persistent_broker();
    settings.tls = broker_tls();
    settings.start = start_broker();
    broker_ = std::make_unique<test::MosquittoBroker>(broker_dir_, settings);
    test::ServerTest::SetUp();
  }
  void TearDown() override {
    test::ServerTest::TearDown();
    const auto dir = broker_->dir();
    broker_.reset();
    std::filesystem::remove_all(dir);
  }
  void adjust(server::ServerConfig& config) const override {
    json mqtt = {{"uri", broker_->uri()}, {"path", "s1/a1/l1/c7"}, {"reconnect_max_s", 0.5}};
    adjust_mqtt(mqtt);
    config.mqtt = server::mqtt_config(mqtt);
    config.shifts = server::shifts_config(
        json::parse(R"([{"name": "all", "start": "00:00", "end": "24:00"}])"));
  }
  void run_cycle(int trials, const std::string& until = "Complete") {
    const auto started = as_admin(verb::post, "/api/v1/cycles",
                                  json{{"recipe", "belly-flat"}, {"trials", trials}}.dump());
    ASSERT_EQ(started.result_int(), 202) << started.body();
    if (!until.empty()) wait_for_state(until, 120.0);
  }
  /// The publisher's status once it has failed to connect `failures` times
  /// (nullopt if it did not within `timeout`): a retried state, with its reason.
  std::optional<server::MqttPublisherStatus> status_after_failures(
      int failures, std::chrono::milliseconds timeout) {
    std::optional<server::MqttPublisherStatus> status;
    const bool failed = test::eventually(
        [&] {
          status = server_->mqtt_status();
          return status && status->connection_failures >= failures;
        },
        timeout, 20ms);
    return failed ? status : std::nullopt;
  }
  long outbox_pending() {
    db::TrialStore store(config_.db);
    return store.outbox_pending_count();
  }
  /// The trial ids in the order they arrived.
  static std::vector<std::int64_t> trial_ids(const test::Subscriber& sub) {
    std::vector<std::int64_t> ids;
    for (const auto& [topic, payload] : sub.on(kPrefix + "trial/")) {
      const json doc = json::parse(payload);
      EXPECT_EQ(topic, kPrefix + "trial/" + std::to_string(doc["trial_id"].get<std::int64_t>()));
      ids.push_back(doc["trial_id"]);
    }
    return ids;
  }

  std::filesystem::path broker_dir_;
  std::unique_ptr<test::MosquittoBroker> broker_;
};

TEST_F(MqttPublishTest, ACyclesTrialsArriveOnceEachInOrderWithStateTagsAndOee) {
  test::Subscriber sub(broker_->uri());
  run_cycle(12);
  ASSERT_TRUE(test::eventually([&] { return trial_ids(sub).size() >= 12; }, 20s))
      << trial_ids(sub).size() << " trials arrived";
  std::this_thread::sleep_for(300ms);  // a duplicate would come now
  const auto ids = trial_ids(sub);
  ASSERT_EQ(ids.size(), 12u);
  for (std::size_t i = 1; i < ids.size(); ++i) EXPECT_EQ(ids[i], ids[i - 1] + 1);
  // Each is GET /trials/{id} without the traces, with the cell.
  const json first = json::parse(sub.on(kPrefix + "trial/").front().second);
  const json stored = json_of(as_admin(verb::get, "/api/v1/trials/" + std::to_string(ids[0])));
  EXPECT_EQ(first["outcome"], stored["outcome"]);
  EXPECT_EQ(first["analytics"], stored["analytics"]);
  EXPECT_TRUE(stored.contains("traces"));
  EXPECT_FALSE(first.contains("traces"));
  EXPECT_EQ(first["cell"], "s1/a1/l1/c7");
  EXPECT_TRUE(test::eventually([&] { return outbox_pending() == 0; }, 5s, 20ms));
  // The states, the tags and OEE.
  std::vector<std::string> states;
  for (const auto& [t, p] : sub.on(kPrefix + "state")) states.push_back(json::parse(p)["state"]);
  EXPECT_NE(std::find(states.begin(), states.end(), "Execute"), states.end());
  ASSERT_TRUE(test::eventually(
      [&] {
        const auto tags = sub.on(kPrefix + "tags");
        return !tags.empty() && json::parse(tags.back().second)["Admin.ProdProcessedCount"] == 12;
      },
      5s));
  const json tags = json::parse(sub.on(kPrefix + "tags").back().second);
  EXPECT_EQ(tags["Status.StateCurrent"], 17);  // Complete
  EXPECT_FALSE(sub.on(kPrefix + "oee").empty());
  EXPECT_EQ(json::parse(sub.on(kPrefix + "oee").back().second)["group_by"], "shift");
}

// A broker with nobody subscribed answers each trial's PUBLISH with a PUBACK
// "no matching subscribers" (MQTT 5 reason code 0x10): the trials stay in the
// outbox and go once a subscriber is there. (paho C 1.3.12, the publisher's
// library before libmosquitto, gave that PUBACK as a success: they were
// marked sent and lost.)
TEST_F(MqttPublishTest, TrialsNobodySubscribedToWaitInTheOutboxUntilASubscriberComes) {
  run_cycle(3);
  ASSERT_TRUE(test::eventually(
      [&] { return server_->mqtt_status()->last_error.find("no subscriber") != std::string::npos; },
      10s, 20ms))
      << server_->mqtt_status()->last_error;
  std::this_thread::sleep_for(300ms);  // another offer, refused again
  EXPECT_EQ(outbox_pending(), 3);
  EXPECT_EQ(server_->mqtt_status()->trials_sent, 0);
  test::Subscriber sub(broker_->uri());
  ASSERT_TRUE(test::eventually([&] { return trial_ids(sub).size() >= 3; }, 20s))
      << trial_ids(sub).size() << " trials arrived";
  EXPECT_EQ(trial_ids(sub), (std::vector<std::int64_t>{1, 2, 3}));
  EXPECT_TRUE(test::eventually([&] { return outbox_pending() == 0; }, 5s, 20ms));
}

// The broker's sessions survive its restart (persistence with a quick
// autosave), so that the test's subscriber misses nothing the broker
// accepted; the publisher's own side is the outbox.
class MqttOutageTest : public MqttPublishTest {
 protected:
  bool persistent_broker() const override { return true; }
  double speed() const override { return 5.0; }
};

TEST_F(MqttOutageTest, TheBrokerKilledMidCycleLosesNoTrial) {
  auto sub = std::make_unique<test::Subscriber>(broker_->uri(), /*persistent=*/true);
  std::this_thread::sleep_for(1500ms);  // the session is saved
  const int kTrials = 10;
  run_cycle(kTrials, "");
  ASSERT_TRUE(test::eventually([&] { return trial_ids(*sub).size() >= 2; }, 60s));
  broker_->kill_now();
  // Trials go on being stored while the broker is away.
  const long before = json_of(as_admin(verb::get, "/api/v1/cell"))["cycle"]["trials_done"];
  ASSERT_TRUE(test::eventually([&] { return outbox_pending() >= 2; }, 60s, 50ms))
      << "no trial was stored during the outage (the cycle was at " << before << ")";
  EXPECT_EQ(json_of(as_admin(verb::get, "/api/v1/cell"))["state"], "Execute");
  ASSERT_TRUE(test::eventually([&] { return !server_->mqtt_status()->connected; }, 10s));
  broker_->start();
  wait_for_state("Complete", 120.0);
  ASSERT_TRUE(test::eventually(
      [&] {
        const auto ids = trial_ids(*sub);
        return std::set<std::int64_t>(ids.begin(), ids.end()).size() >= kTrials;
      },
      30s, 20ms))
      << trial_ids(*sub).size() << " messages";
  const auto ids = trial_ids(*sub);
  const std::set<std::int64_t> unique(ids.begin(), ids.end());
  EXPECT_EQ(unique.size(), static_cast<std::size_t>(kTrials));
  EXPECT_EQ(*unique.rbegin() - *unique.begin() + 1, kTrials);  // none missing
  EXPECT_TRUE(test::eventually([&] { return outbox_pending() == 0; }, 10s));
  EXPECT_GE(server_->mqtt_status()->connection_failures, 1);
}

class MqttNoBrokerTest : public MqttPublishTest {
 protected:
  bool start_broker() const override { return false; }
  void adjust_mqtt(json& mqtt) const override { mqtt["outbox_max_rows"] = 3; }
};

TEST_F(MqttNoBrokerTest, AFullOutboxRaisesItsAlarmAndTheCellKeepsRunning) {
  run_cycle(6);
  EXPECT_EQ(outbox_pending(), 3);
  json cell;
  ASSERT_TRUE(test::eventually(
      [&] {
        cell = json_of(as_admin(verb::get, "/api/v1/cell"));
        for (const json& a : cell["alarms"])
          if (a["code"] == "mqtt_outbox_full") return true;
        return false;
      },
      5s, 20ms))
      << cell.dump();
  EXPECT_EQ(cell["state"], "Complete");
  // One alarm, however many trials missed the outbox.
  EXPECT_EQ(std::count_if(cell["alarms"].begin(), cell["alarms"].end(),
                          [](const json& a) { return a["code"] == "mqtt_outbox_full"; }),
            1);
  // The connection is a retried state, with its reason in words.
  const auto status = status_after_failures(1, 10s);
  ASSERT_TRUE(status) << "the publisher did not retry";
  EXPECT_FALSE(status->connected);
  EXPECT_NE(status->last_error.find("unreachable"), std::string::npos) << status->last_error;
  // A second cycle runs too.
  as_admin(verb::post, "/api/v1/cell/reset");
  run_cycle(2);
}

// A backlog left by an outage drains in order once the broker is there: the
// rate it drains at is printed (what a plant's broker outage costs to catch up).
class MqttBacklogTest : public MqttPublishTest {
 protected:
  bool start_broker() const override { return false; }
  // Backed off by the time the broker comes, the publisher connects after the
  // test's subscriber (which must not miss the first messages).
  void adjust_mqtt(json& mqtt) const override { mqtt["reconnect_max_s"] = 30.0; }
};

TEST_F(MqttBacklogTest, ABacklogDrainsInOrderWhenTheBrokerComesAndItsRateIsPrinted) {
  const int kTrials = 200;
  run_cycle(kTrials);
  ASSERT_EQ(outbox_pending(), kTrials);
  broker_->start();
  test::Subscriber sub(broker_->uri());
  std::optional<std::chrono::steady_clock::time_point> first;
  ASSERT_TRUE(test::eventually(
      [&] {
        const auto n = trial_ids(sub).size();
        if (n > 0 && !first) first = std::chrono::steady_clock::now();
        return n >= static_cast<std::size_t>(kTrials);
      },
      60s, 1ms));
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - *first).count();
  const auto ids = trial_ids(sub);
  for (std::size_t i = 1; i < ids.size(); ++i) ASSERT_EQ(ids[i], ids[i - 1] + 1);
  std::printf("mqtt backlog: %d trials drained in %.3f s (%.0f trials/s, first to last message)\n",
              kTrials, s, (kTrials - 1) / s);
  EXPECT_TRUE(test::eventually([&] { return outbox_pending() == 0; }, 10s));
}

class MqttCredentialsTest : public MqttPublishTest {
 protected:
  std::string broker_conf() const override {
    return "allow_anonymous false\npassword_file " + (broker_dir_ / "passwd").string() + "\n";
  }
  void prepare_broker() const override {
    const std::string command = "mosquitto_passwd -b -c " + (broker_dir_ / "passwd").string() +
                                " cell7 the-password >/dev/null 2>&1";
    ASSERT_EQ(std::system(command.c_str()), 0);
  }
  void adjust_mqtt(json& mqtt) const override {
    std::ofstream(broker_dir_ / "wrong-pw") << "not-the-password\n";
    mqtt["username"] = "cell7";
    mqtt["password_file"] = (broker_dir_ / "wrong-pw").string();
  }
};

TEST_F(MqttCredentialsTest, BadCredentialsAreARetriedStateWithAClearReason) {
  const auto status = status_after_failures(2, 10s);
  ASSERT_TRUE(status) << "the publisher did not retry";
  EXPECT_FALSE(status->connected);
  EXPECT_NE(status->last_error.find("refused"), std::string::npos) << status->last_error;
  // The cell runs all the same.
  run_cycle(2);
}

// ssl:// with the config's ca_file against a TLS listener whose CA and
// server certificate the test made with the openssl CLI.
class MqttTlsTest : public MqttPublishTest {
 protected:
  std::optional<test::BrokerTls> broker_tls() const override {
    return test::make_test_certificates(broker_dir_ / "tls");
  }
  /// The CA the cell is given: the broker's own.
  virtual std::filesystem::path cell_ca() const { return broker_dir_ / "tls" / "ca.pem"; }
  void adjust_mqtt(json& mqtt) const override {
    mqtt["uri"] = broker_->tls_uri();
    mqtt["ca_file"] = cell_ca().string();
  }
};

TEST_F(MqttTlsTest, TrialsArriveOverTls) {
  // The test listens on the plain listener of the same broker.
  test::Subscriber sub(broker_->uri());
  ASSERT_TRUE(test::eventually([&] { return server_->mqtt_status()->connected; }, 10s))
      << server_->mqtt_status()->last_error;
  run_cycle(4);
  ASSERT_TRUE(test::eventually([&] { return trial_ids(sub).size() >= 4; }, 20s))
      << trial_ids(sub).size() << " trials arrived";
  EXPECT_EQ(trial_ids(sub), (std::vector<std::int64_t>{1, 2, 3, 4}));
  // Marked sent on their PUBACKs, a moment after they arrived.
  EXPECT_TRUE(test::eventually([&] { return outbox_pending() == 0; }, 5s, 20ms));
}

class MqttWrongCaTest : public MqttTlsTest {
 protected:
  std::filesystem::path cell_ca() const override {
    return test::make_test_certificates(broker_dir_ / "other-ca").ca;
  }
};

TEST_F(MqttWrongCaTest, AnUntrustedBrokerIsARetriedStateInWordsAndTheCellRuns) {
  const auto status = status_after_failures(2, 15s);
  ASSERT_TRUE(status) << "the publisher did not retry";
  EXPECT_FALSE(status->connected);
  EXPECT_EQ(status->last_error,
            "the TLS handshake failed: the broker's certificate is not trusted (it is not signed "
            "by the CA in ca_file, or not issued for this host)");
  // Words of ours, not OpenSSL's.
  EXPECT_EQ(status->last_error.find("error:"), std::string::npos);
  EXPECT_EQ(status->last_error.find("SSL"), std::string::npos);
  run_cycle(3);
  EXPECT_EQ(outbox_pending(), 3);
  EXPECT_FALSE(server_->mqtt_status()->connected);
}

// ssl:// at the broker's plain listener: named as that, not as a broker that
// is down, and the cell runs.
class MqttSslAtAPlainListenerTest : public MqttTlsTest {
 protected:
  void adjust_mqtt(json& mqtt) const override {
    MqttTlsTest::adjust_mqtt(mqtt);
    mqtt["uri"] = "ssl://" + broker_->uri().substr(std::string("tcp://").size());
  }
};

TEST_F(MqttSslAtAPlainListenerTest, IsNamedAsAPlainListenerAndTheCellRuns) {
  const auto status = status_after_failures(1, 15s);
  ASSERT_TRUE(status) << "the publisher did not retry";
  EXPECT_FALSE(status->connected);
  EXPECT_NE(status->last_error.find("is it a plain MQTT listener? use tcp:// for it"),
            std::string::npos)
      << status->last_error;
  run_cycle(2);
  EXPECT_EQ(outbox_pending(), 2);
}

TEST(MqttConfigCli, AMalformedMqttSectionStopsTheStartWithExit2) {
  const auto dir =
      std::filesystem::temp_directory_path() / ("pickcell-mqtt-cli-" + std::to_string(getpid()));
  std::filesystem::create_directories(dir);
  std::ofstream(dir / "bad.json")
      << R"({"mqtt": {"uri": "http://broker:1883", "path": "s/a/l/c"}})";
  const auto run = test::run_cli(
      "serve --port 0 --db " + (dir / "x.db").string() + " --config " + (dir / "bad.json").string(),
      "timeout 20 ");
  EXPECT_EQ(run.exit_code, 2) << run.output;
  EXPECT_NE(run.output.find("/mqtt/uri"), std::string::npos) << run.output;
  std::ofstream(dir / "nopw.json")
      << R"({"mqtt": {"uri": "tcp://127.0.0.1:1", "path": "s/a/l/c", "username": "u", "password_file": "/nonexistent"}})";
  const auto nopw = test::run_cli("serve --port 0 --db " + (dir / "y.db").string() + " --config " +
                                      (dir / "nopw.json").string(),
                                  "timeout 20 ");
  EXPECT_EQ(nopw.exit_code, 2) << nopw.output;
  EXPECT_NE(nopw.output.find("password_file"), std::string::npos) << nopw.output;
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace pickcell

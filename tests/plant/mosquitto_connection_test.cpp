// The publisher's connection to a real Mosquitto on loopback: a turn of it
// waits for the broker, however many publishes went out before.

#include "../../server/src/plant/mosquitto_connection.hpp"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "mosquitto_broker.hpp"
#include "temp_dir_test.hpp"

namespace pickcell::server {
namespace {

using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;

class MosquittoConnectionTest : public test::TempDirTest {};

TEST_F(MosquittoConnectionTest, AQuietTurnWaitsItsTimeoutHoweverManyTrialsWentOut) {
  test::MosquittoBroker broker(dir_ / "broker");
  const MqttConfig config = mqtt_config({{"uri", broker.uri()}, {"path", "s1/a1/l1/c7"}});
  MosquittoConnection conn(config, "", config.topic_prefix() + "state", R"({"state":"offline"})");
  std::string library_text;
  ASSERT_EQ(conn.connect(5s, library_text), "") << library_text;

  // Nobody subscribes: each PUBACK says so (0x10), and still comes.
  constexpr int kPublishes = 100;
  for (int i = 0; i < kPublishes; ++i)
    ASSERT_GE(conn.publish(config.topic_prefix() + "trial/" + std::to_string(i), "{}", false), 0);
  std::size_t acked = 0;
  const auto deadline = Clock::now() + 10s;
  while (acked < kPublishes && Clock::now() < deadline) {
    ASSERT_TRUE(conn.loop(20ms));
    acked += conn.take_acks().size();
  }
  ASSERT_EQ(acked, static_cast<std::size_t>(kPublishes));

  // Nothing more comes, so each turn waits out its 50 ms. (Over
  // mosquitto_loop, the publishes' wake-up bytes made about a hundred turns
  // return at once: the publisher's loop turned once a trial.)
  int turns = 0;
  const auto t0 = Clock::now();
  while (Clock::now() - t0 < 200ms) {
    ASSERT_TRUE(conn.loop(50ms));
    ++turns;
  }
  EXPECT_LE(turns, 6);
  EXPECT_TRUE(conn.take_acks().empty());
}

}  // namespace
}  // namespace pickcell::server

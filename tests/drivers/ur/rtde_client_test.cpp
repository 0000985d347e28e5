// The RTDE client against the fake UR controller on loopback: the whole
// handshake and the stream, the command registers moving the TCP, the digital
// outputs with their masks, and every failure the client must name.

#include "pickcell/drivers/ur/rtde_client.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <functional>
#include <thread>

#include "eventually.hpp"
#include "fakes/ur/fake_ur_arm_config.hpp"
#include "fakes/ur/fake_ur_controller.hpp"
#include "pickcell/core/errors.hpp"
#include "pickcell/drivers/ur/dashboard_client.hpp"

namespace pickcell::drivers::ur {
namespace {

using fakes::FakeUrController;
using namespace std::chrono_literals;

RtdeConfig config_for(const FakeUrController& fake, double hz = 125.0) {
  RtdeConfig c;
  c.port = fake.rtde_port();
  c.frequency_hz = hz;
  return c;
}

using test::eventually;

std::string what_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::exception& e) {
    return e.what();
  }
  return "(nothing thrown)";
}

TEST(RtdeClient, HandshakeReadsTheVersionAndStreamsTheRobotState) {
  FakeUrController fake;
  fake.set_controller_version(5, 12, 1, 4242);
  fake.set_tcp_pose({0.1, -0.2, 0.3, 0.0, 3.1, 0.05});
  fake.set_tcp_force({1.0, 2.0, -30.0, 0.1, 0.2, 0.3});
  fake.set_analog_inputs(2.5, 7.25, 0.5);
  fake.set_digital_inputs(0b1010);
  RtdeClient client(config_for(fake, 250.0));
  client.connect();
  EXPECT_EQ(client.controller_version().major, 5u);
  EXPECT_EQ(client.controller_version().minor, 12u);
  EXPECT_EQ(client.controller_version().build, 4242u);
  EXPECT_DOUBLE_EQ(fake.stream_frequency_hz(), 250.0);
  EXPECT_FALSE(client.latest());
  client.start();
  ASSERT_TRUE(eventually([&] { return client.packages_received() >= 5; }));
  const auto s = client.latest();
  ASSERT_TRUE(s);
  EXPECT_EQ(s->actual_tcp_pose, (std::array<double, 6>{0.1, -0.2, 0.3, 0.0, 3.1, 0.05}));
  EXPECT_EQ(s->actual_tcp_force, (std::array<double, 6>{1.0, 2.0, -30.0, 0.1, 0.2, 0.3}));
  EXPECT_EQ(s->robot_mode, 7);
  EXPECT_EQ(s->safety_mode, static_cast<std::int32_t>(UrSafetyMode::kNormal));
  EXPECT_EQ(s->safety_status_bits, kSafetyNormalBit);
  EXPECT_TRUE(s->robot_status_bits & kRobotPowerOnBit);
  EXPECT_FALSE(s->robot_status_bits & kRobotProgramRunningBit);
  EXPECT_EQ(s->runtime_state, 1u);  // STOPPED
  EXPECT_EQ(s->digital_input_bits, 0b1010u);
  EXPECT_DOUBLE_EQ(s->standard_analog_input0, 2.5);
  EXPECT_DOUBLE_EQ(s->standard_analog_input1, 7.25);
  EXPECT_DOUBLE_EQ(s->tool_analog_input0, 0.5);
  EXPECT_GE(s->sequence, 4u);
  EXPECT_LE(s->arrival, std::chrono::steady_clock::now());
  EXPECT_FALSE(client.lost());
  // Every package is also queued for drain(), in order, with rising arrival times.
  std::vector<UrState> all;
  client.drain(all);
  ASSERT_GE(all.size(), 5u);
  for (std::size_t i = 0; i < all.size(); ++i) {
    EXPECT_EQ(all[i].sequence, i);
    if (i > 0) {
      EXPECT_GE(all[i].arrival, all[i - 1].arrival);
    }
  }
  EXPECT_EQ(client.packages_dropped(), 0u);
  // Pausing stops the stream without losing the link.
  ASSERT_EQ(client.pause(), PortStatus::kOk);
  std::this_thread::sleep_for(50ms);
  const auto paused_at = client.packages_received();
  std::this_thread::sleep_for(100ms);
  EXPECT_LE(client.packages_received(), paused_at + 1);
  EXPECT_FALSE(client.lost());
}

TEST(RtdeClient, CommandRegistersMoveTheTcpOnceTheProgramPlays) {
  FakeUrController fake;
  fake.add_program("pickcell.urp");
  RtdeClient client(config_for(fake));
  client.connect();
  client.start();
  const std::array<double, 6> target{0.35, 0.05, 0.4, 0.0, 3.14159, 0.0};
  ASSERT_EQ(client.write_registers(
                {1}, {target[0], target[1], target[2], target[3], target[4], target[5], 1.0}),
            PortStatus::kOk);
  ASSERT_TRUE(eventually([&] { return fake.int_registers()[24] == 1; }));
  EXPECT_DOUBLE_EQ(fake.double_registers()[24], 0.35);
  EXPECT_DOUBLE_EQ(fake.double_registers()[30], 1.0);
  // Stopped: the arm stays where it is.
  std::this_thread::sleep_for(30ms);
  EXPECT_DOUBLE_EQ(fake.tcp_pose()[0], 0.3);
  DashboardClient dashboard({"127.0.0.1", fake.dashboard_port(), 2.0});
  dashboard.connect();
  ASSERT_TRUE(dashboard.load("pickcell.urp").done);
  ASSERT_TRUE(dashboard.play().done);
  ASSERT_TRUE(eventually([&] {
    const auto s = client.latest();
    return s && s->actual_tcp_pose == target;
  }));
  const auto s = client.latest();
  EXPECT_TRUE(s->robot_status_bits & kRobotProgramRunningBit);
  EXPECT_EQ(s->runtime_state, 2u);  // PLAYING
}

TEST(RtdeClient, DigitalOutputsFollowTheirMasks) {
  FakeUrController fake;
  RtdeClient client(config_for(fake));
  client.connect();
  client.start();
  ASSERT_EQ(client.write_digital_outputs({0b0000'0101, 0b0000'0101, 0, 0}), PortStatus::kOk);
  ASSERT_TRUE(eventually([&] { return fake.digital_outputs() == 0b0101u; }));
  // A masked write changes only the masked bits; configurable outputs are bits 8..15.
  ASSERT_EQ(client.write_digital_outputs({0b0000'0100, 0, 0b1, 0b1}), PortStatus::kOk);
  ASSERT_TRUE(eventually([&] { return fake.digital_outputs() == 0b1'0000'0001u; }));
  ASSERT_TRUE(eventually([&] {
    const auto s = client.latest();
    return s && s->digital_output_bits == 0b1'0000'0001u;
  }));
}

TEST(RtdeClient, AFullDrainQueueDropsTheOldest) {
  FakeUrController fake;
  RtdeConfig c = config_for(fake, 500.0);
  c.queue_capacity = 8;
  RtdeClient client(c);
  client.connect();
  client.start();
  ASSERT_TRUE(eventually([&] { return client.packages_received() >= 20; }));
  client.pause();
  std::vector<UrState> got;
  EXPECT_EQ(client.drain(got), 8u);
  EXPECT_EQ(client.packages_dropped(), client.packages_received() - 8);
  EXPECT_EQ(got.back().sequence, client.packages_received() - 1);
  EXPECT_EQ(client.drain(got), 0u);
}

TEST(RtdeClient, EveryConsumerGetsEveryPackageAndDropsOnlyItsOwnOldest) {
  FakeUrController fake;
  RtdeConfig c = config_for(fake, 500.0);
  c.queue_capacity = 32;  // 64 ms at 500 Hz: the drain loop keeps up on a shared machine
  RtdeClient client(c);
  std::atomic<std::uint64_t> called{0};
  const auto second = client.add_consumer([&](const UrState&) { ++called; });
  const auto third = client.add_consumer();
  client.connect();
  client.start();
  std::vector<UrState> first, seconds;
  // The default consumer and the second are drained often; the third never.
  while (client.packages_received() < 80) {
    client.drain(first);
    client.drain(second, seconds);
    std::this_thread::sleep_for(2ms);
  }
  ASSERT_EQ(client.pause(), PortStatus::kOk);
  std::this_thread::sleep_for(20ms);
  client.drain(first);
  client.drain(second, seconds);
  std::vector<UrState> thirds;
  EXPECT_EQ(client.drain(third, thirds), 32u);
  const std::uint64_t n = client.packages_received();
  ASSERT_EQ(first.size(), n);
  ASSERT_EQ(seconds.size(), n);
  for (std::size_t i = 0; i < n; ++i) {
    EXPECT_EQ(first[i].sequence, i);
    EXPECT_EQ(seconds[i].sequence, i);
  }
  EXPECT_EQ(called.load(), n);
  EXPECT_EQ(client.packages_dropped(), 0u);
  EXPECT_EQ(client.packages_dropped(second), 0u);
  EXPECT_EQ(client.packages_dropped(third), n - 32);
  EXPECT_EQ(thirds.back().sequence, n - 1);
  // Removed, a consumer's callback never runs again; a restart after the
  // pause streams again (the reader thread takes the reply).
  client.remove_consumer(second);
  client.start();
  ASSERT_TRUE(eventually([&] { return client.packages_received() >= n + 10; }));
  EXPECT_EQ(called.load(), n);
  EXPECT_EQ(client.drain(second, seconds), 0u);
}

TEST(RtdeClient, NotFoundNamesTheVariable) {
  FakeUrController fake;
  fake.set_variable_missing("tool_analog_input0");  // an older controller
  RtdeClient client(config_for(fake));
  try {
    client.connect();
    FAIL() << "connected without tool_analog_input0";
  } catch (const InvalidInput& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("output 'tool_analog_input0'"), std::string::npos) << what;
    EXPECT_NE(what.find("NOT_FOUND"), std::string::npos) << what;
  }
  FakeUrController other;
  other.set_variable_missing("input_double_register_31");
  RtdeClient inputs(config_for(other));
  const std::string what = what_of([&] { inputs.connect(); });
  EXPECT_NE(what.find("input 'input_double_register_31'"), std::string::npos) << what;
}

TEST(RtdeClient, InUseNamesTheVariable) {
  FakeUrController fake;
  fake.set_input_in_use("input_double_register_26");
  RtdeClient client(config_for(fake));
  const std::string what = what_of([&] { client.connect(); });
  EXPECT_NE(what.find("input_double_register_26"), std::string::npos) << what;
  EXPECT_NE(what.find("IN_USE"), std::string::npos) << what;
  EXPECT_THROW(client.connect(), IoError);
  EXPECT_FALSE(client.connected());
}

TEST(RtdeClient, ASecondClientFindsTheRegistersInUse) {
  FakeUrController fake;
  RtdeClient first(config_for(fake));
  first.connect();
  RtdeClient second(config_for(fake));
  const std::string what = what_of([&] { second.connect(); });
  EXPECT_NE(what.find("'input_int_register_24' is in use"), std::string::npos) << what;
  // Once the first lets go, the registers are free again.
  first.disconnect();
  EXPECT_TRUE(eventually([&] {
    try {
      second.connect();
      return true;
    } catch (const IoError&) {
      return false;
    }
  }));
}

TEST(RtdeClient, RefusedProtocolVersionIsAClearError) {
  FakeUrController fake;
  fake.set_accept_protocol_version(false);
  RtdeClient client(config_for(fake));
  const std::string what = what_of([&] { client.connect(); });
  EXPECT_NE(what.find("refused RTDE protocol version 2"), std::string::npos) << what;
  EXPECT_THROW(client.connect(), IoError);
}

TEST(RtdeClient, ACb3ControllerCannotStreamAt500Hz) {
  FakeUrController fake;
  fake.set_controller_version(3, 15, 7, 0);
  RtdeClient fast(config_for(fake, 500.0));
  try {
    fast.connect();
    FAIL() << "500 Hz accepted on a CB3";
  } catch (const InvalidInput& e) {
    EXPECT_EQ(e.field(), "/frequency_hz");
  }
  RtdeClient slow(config_for(fake, 125.0));
  EXPECT_NO_THROW(slow.connect());
}

TEST(RtdeClient, NoControllerIsAnIoErrorWithTheAddress) {
  int port = 0;
  {
    FakeUrController fake;
    port = fake.rtde_port();
  }  // closed: nothing listens there now
  RtdeConfig c;
  c.port = port;
  RtdeClient client(c);
  const std::string what = what_of([&] { client.connect(); });
  EXPECT_NE(what.find("127.0.0.1:" + std::to_string(port)), std::string::npos) << what;
}

TEST(RtdeClient, ProtectiveStopShowsInSafetyModeAndStatusBits) {
  FakeUrController fake;
  RtdeClient client(config_for(fake));
  client.connect();
  client.start();
  ASSERT_TRUE(eventually([&] { return client.latest().has_value(); }));
  fake.inject_protective_stop();
  ASSERT_TRUE(eventually([&] {
    const auto s = client.latest();
    return s && s->safety_mode == static_cast<std::int32_t>(UrSafetyMode::kProtectiveStop);
  }));
  const auto s = client.latest();
  EXPECT_TRUE(s->safety_status_bits & kSafetyProtectiveStopBit);
  EXPECT_TRUE(s->safety_status_bits & kSafetyStoppedDueToSafetyBit);
  EXPECT_FALSE(s->safety_status_bits & kSafetyNormalBit);
  fake.clear_protective_stop();
  ASSERT_TRUE(eventually([&] {
    const auto s2 = client.latest();
    return s2 && s2->safety_status_bits == kSafetyNormalBit;
  }));
}

TEST(RtdeClient, ADroppedConnectionIsReportedWithTheReason) {
  FakeUrController fake;
  RtdeClient client(config_for(fake));
  client.connect();
  client.start();
  ASSERT_TRUE(eventually([&] { return client.packages_received() > 0; }));
  fake.drop_connections();
  ASSERT_TRUE(eventually([&] { return client.lost(); }));
  EXPECT_EQ(client.lost_reason(), "the controller closed the RTDE connection");
  EXPECT_EQ(client.write_registers({1}, {}), PortStatus::kNotActive);
  // And it connects again.
  client.connect();
  client.start();
  EXPECT_TRUE(eventually([&] { return client.packages_received() > 0; }));
}

TEST(RtdeClient, AStalledStreamIsLostAfterTheStaleTime) {
  FakeUrController fake;
  RtdeConfig c = config_for(fake);
  c.stale_after_s = 0.2;
  RtdeClient client(c);
  client.connect();
  client.start();
  ASSERT_TRUE(eventually([&] { return client.packages_received() > 0; }));
  fake.stall_stream(true);
  ASSERT_TRUE(eventually([&] { return client.lost(); }));
  EXPECT_EQ(client.lost_reason().rfind("no RTDE data package for ", 0), 0u) << client.lost_reason();
}

/// Streams, then injects `bytes`; returns the client's lost reason (empty if
/// still streaming 200 ms later).
std::string after_injecting(const std::vector<std::uint8_t>& bytes, std::string* text = nullptr) {
  FakeUrController fake;
  RtdeClient client(config_for(fake));
  client.connect();
  client.start();
  EXPECT_TRUE(eventually([&] { return client.packages_received() > 0; }));
  fake.inject_rtde_bytes(bytes);
  eventually([&] { return client.lost() || (text && !client.last_text_message().empty()); });
  std::this_thread::sleep_for(200ms);
  const auto before = client.packages_received();
  if (!client.lost()) {
    EXPECT_TRUE(eventually([&] { return client.packages_received() > before; }));
  }
  if (text) *text = client.last_text_message();
  return client.lost_reason();
}

TEST(RtdeClient, HostileBytesMidStreamLoseTheLinkWithTheReason) {
  EXPECT_EQ(after_injecting({0xFF, 0xFF, 'U'}),
            "the RTDE stream is out of step (a package size out of range)");
  EXPECT_EQ(after_injecting({0x00, 0x02, 'U'}),
            "the RTDE stream is out of step (a package size out of range)");
  EXPECT_EQ(after_injecting({0x00, 0x03, '!'}),
            "the RTDE stream is out of step (an unknown package type)");
  // A data package of the right recipe id but the wrong length.
  EXPECT_EQ(after_injecting({0x00, 0x08, 'U', 1, 0, 0, 0, 0}),
            "a data package that does not match the output recipe");
}

TEST(RtdeClient, TextMessagesAreKeptAndTheStreamGoesOn) {
  std::string text;
  const std::vector<std::uint8_t> m{0,   15, 'M', 5,   'h', 'e', 'l', 'l',
                                    'o', 4,  'r', 't', 'd', 'e', 2};
  EXPECT_EQ(after_injecting(m, &text), "");
  EXPECT_EQ(text, "rtde: hello");
}

TEST(RtdeClient, MisuseAndBadSettingsThrow) {
  RtdeConfig c;
  c.frequency_hz = 501.0;
  EXPECT_THROW(RtdeClient{c}, InvalidInput);
  c.frequency_hz = 0.0;
  EXPECT_THROW(RtdeClient{c}, InvalidInput);
  c = RtdeConfig{};
  c.port = 70000;
  EXPECT_THROW(RtdeClient{c}, InvalidInput);
  c = RtdeConfig{};
  RtdeClient client(c);
  EXPECT_THROW(client.start(), StateError);
  EXPECT_EQ(client.write_registers({1}, {}), PortStatus::kNotActive);
  EXPECT_EQ(client.pause(), PortStatus::kNotActive);
  EXPECT_EQ(rtde_output_names().size(), 15u);
}

}  // namespace
}  // namespace pickcell::drivers::ur

// The ur-io vacuum on the fake UR controller: valves and blow-off on the
// digital outputs with their masks, the vacuum from the analog inputs the
// fake's ejectors drive, every RTDE package reaching both the vacuum and the
// arm's payload drain, the meat classifier's trace analytics on the real
// sample stream, and a lost link.

#include "pickcell/drivers/ur/ur_io_vacuum.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <thread>

#include "eventually.hpp"
#include "fakes/ur/fake_ur_arm_config.hpp"
#include "fakes/ur/fake_ur_controller.hpp"
#include "pickcell/core/errors.hpp"
#include "pickcell/core/meat/trace_analytics.hpp"
#include "pickcell/drivers/steady_cell_clock.hpp"
#include "pickcell/drivers/ur/ur_robot_arm.hpp"

namespace pickcell::drivers::ur {
namespace {

using fakes::FakeUrController;
using namespace std::chrono_literals;

constexpr double kPaPerVolt = 8000.0;

UrIoVacuumConfig vacuum_config() {
  UrIoVacuumConfig c;
  c.valves = {0, 1, 8};
  c.blow_off = {3, 4, 9};
  c.sensors = {"standard_analog_input0", "standard_analog_input1", "tool_analog_input0"};
  c.volts_to_pa = {kPaPerVolt, 0.0};
  c.blow_off_s = 0.15;
  return c;
}

/// The fake with one ejector per cup of vacuum_config(), `level_v` at full vacuum.
void add_ejectors(FakeUrController& fake, double level_v, double tau_s) {
  const UrIoVacuumConfig c = vacuum_config();
  for (int cup = 0; cup < 3; ++cup)
    fake.add_ejector(c.valves[cup], c.blow_off[cup], cup, level_v, tau_s);
}

using test::eventually;

/// An active arm and vacuum on `fake`.
struct Rig {
  explicit Rig(FakeUrController& fake, UrIoVacuumConfig config = vacuum_config())
      : arm(fakes::arm_config_for(fake), [this] { return clock.now_s(); }), vacuum(config, arm) {
    arm.configure();
    arm.activate();
    vacuum.configure();
    vacuum.activate();
  }
  SteadyCellClock clock;
  UrRobotArm arm;
  UrIoVacuum vacuum;
};

std::vector<float> of_cup(const std::vector<VacuumSample>& samples, std::size_t cup) {
  std::vector<float> v;
  for (const VacuumSample& s : samples)
    if (s.cup == cup) v.push_back(s.vacuum_pa);
  return v;
}

bool bit(std::uint64_t bits, int n) { return (bits >> n) & 1u; }

TEST(UrIoVacuum, AValveRaisesItsCupsVacuumAndOffOrBlowOffLowersIt) {
  FakeUrController fake;
  add_ejectors(fake, 8.0, 0.03);
  Rig rig(fake);
  EXPECT_EQ(rig.vacuum.cup_count(), 3u);
  EXPECT_EQ(rig.vacuum.sample_rate_hz(), 250.0);
  ASSERT_EQ(rig.vacuum.set_valve(0, true), PortStatus::kOk);
  ASSERT_EQ(rig.vacuum.set_valve(2, true), PortStatus::kOk);
  std::this_thread::sleep_for(300ms);  // ten time constants
  std::vector<VacuumSample> samples;
  ASSERT_EQ(rig.vacuum.drain_samples(samples), PortStatus::kOk);
  const auto cup0 = of_cup(samples, 0);
  ASSERT_GT(cup0.size(), 40u);
  EXPECT_LT(cup0.front(), 0.5f * 8.0f * kPaPerVolt);  // it rose during the window...
  EXPECT_NEAR(cup0.back(), 8.0 * kPaPerVolt, 0.02 * 8.0 * kPaPerVolt);  // ...to the level
  EXPECT_NEAR(of_cup(samples, 2).back(), 8.0 * kPaPerVolt, 0.02 * 8.0 * kPaPerVolt);
  EXPECT_EQ(of_cup(samples, 1).back(), 0.0f);  // its valve stayed closed
  for (std::size_t i = 1; i < samples.size(); ++i) EXPECT_GE(samples[i].t_s, samples[i - 1].t_s);

  // Off: cup 0 decays with the time constant; blow-off: cup 2 five times faster.
  ASSERT_EQ(rig.vacuum.set_valve(0, false), PortStatus::kOk);
  ASSERT_EQ(rig.vacuum.blow_off(2), PortStatus::kOk);
  ASSERT_TRUE(eventually([&] { return bit(fake.digital_outputs(), 9); }));  // the pulse is on
  EXPECT_FALSE(bit(fake.digital_outputs(), 8));                             // and the valve off
  std::this_thread::sleep_for(60ms);
  samples.clear();
  ASSERT_EQ(rig.vacuum.drain_samples(samples), PortStatus::kOk);
  const auto off = of_cup(samples, 0);
  const auto blown = of_cup(samples, 2);
  ASSERT_EQ(off.size(), blown.size());
  for (std::size_t i = 1; i < off.size(); ++i) EXPECT_LE(off[i], off[i - 1]) << i;
  EXPECT_LT(off.back(), 0.5f * 8.0f * kPaPerVolt);
  // In the package where the closed valve's cup has lost a fifth, the blown
  // one has lost more than half of what the other still holds.
  std::size_t k = 0;
  while (k < off.size() && off[k] > 0.8f * 8.0f * kPaPerVolt) ++k;
  ASSERT_LT(k, off.size());
  EXPECT_LT(blown[k], 0.5f * off[k]) << k;
  // The timer thread ends the pulse after blow_off_s.
  ASSERT_TRUE(eventually([&] { return !bit(fake.digital_outputs(), 9); }));
  EXPECT_FALSE(bit(fake.digital_outputs(), 8));
}

TEST(UrIoVacuum, ItsWritesLeaveEveryOtherOutputAsItWas) {
  FakeUrController fake;
  Rig rig(fake);
  // Outputs that belong to someone else (a conveyor, a light): 2, 5 and 12.
  ASSERT_EQ(
      rig.arm.rtde().write_digital_outputs(masked_outputs({{2, true}, {5, true}, {12, true}})),
      PortStatus::kOk);
  const std::uint64_t others = (1u << 2) | (1u << 5) | (1u << 12);
  ASSERT_TRUE(eventually([&] { return fake.digital_outputs() == others; }));
  ASSERT_EQ(rig.vacuum.set_valve(2, true), PortStatus::kOk);  // output 8, configurable
  ASSERT_EQ(rig.vacuum.set_valve(0, true), PortStatus::kOk);  // output 0, standard
  ASSERT_TRUE(eventually([&] { return fake.digital_outputs() == (others | 1u | (1u << 8)); }));
  ASSERT_EQ(rig.vacuum.blow_off(0), PortStatus::kOk);  // 0 off, 3 on
  ASSERT_TRUE(
      eventually([&] { return fake.digital_outputs() == (others | (1u << 3) | (1u << 8)); }));
  ASSERT_TRUE(eventually([&] { return fake.digital_outputs() == (others | (1u << 8)); }));
  rig.vacuum.deactivate();  // every valve and blow-off off, nothing else
  ASSERT_TRUE(eventually([&] { return fake.digital_outputs() == others; }));
}

TEST(UrIoVacuum, MaskedOutputsSplitStandardAndConfigurable) {
  const UrDigitalOutputs o = masked_outputs({{0, true}, {7, false}, {8, true}, {15, true}});
  EXPECT_EQ(o.standard_mask, 0x81);
  EXPECT_EQ(o.standard, 0x01);
  EXPECT_EQ(o.configurable_mask, 0x81);
  EXPECT_EQ(o.configurable, 0x81);
  EXPECT_THROW(masked_outputs({{16, true}}), InvalidInput);
}

TEST(UrIoVacuum, EveryPackageReachesTheVacuumTheLiveTapAndThePayloadDrain) {
  FakeUrController fake;
  add_ejectors(fake, 2.0, 0.05);
  fake.set_tcp_force({0.0, 0.0, -9.80665, 0.0, 0.0, 0.0});
  Rig rig(fake);
  BoundedQueue<VacuumSample> tap(100000);
  rig.vacuum.set_live_tap(&tap);
  // A window with no package at its edges: pause, empty every queue, restart.
  ASSERT_EQ(rig.arm.rtde().pause(), PortStatus::kOk);
  std::this_thread::sleep_for(20ms);
  std::vector<VacuumSample> vacuum;
  std::vector<PayloadSample> payload;
  rig.vacuum.drain_samples(vacuum);
  rig.arm.drain_payload(payload);
  (void)tap.drain();
  vacuum.clear();
  payload.clear();
  const std::uint64_t before = rig.arm.rtde().packages_received();
  rig.arm.rtde().start();
  ASSERT_EQ(rig.vacuum.set_valve(1, true), PortStatus::kOk);
  std::this_thread::sleep_for(400ms);
  ASSERT_EQ(rig.arm.rtde().pause(), PortStatus::kOk);
  std::this_thread::sleep_for(20ms);
  const std::uint64_t packages = rig.arm.rtde().packages_received() - before;
  ASSERT_GT(packages, 50u);
  ASSERT_EQ(rig.vacuum.drain_samples(vacuum), PortStatus::kOk);
  rig.arm.drain_payload(payload);
  const std::vector<VacuumSample> tapped = tap.drain();
  ASSERT_EQ(payload.size(), packages);
  ASSERT_EQ(vacuum.size(), 3 * packages);
  ASSERT_EQ(tapped.size(), vacuum.size());
  for (std::size_t i = 0; i < payload.size(); ++i) {
    for (std::size_t cup = 0; cup < 3; ++cup) {
      const VacuumSample& v = vacuum[3 * i + cup];
      EXPECT_EQ(v.cup, cup);
      // The same package, on the same cell clock.
      EXPECT_EQ(v.t_s, payload[i].t_s);
      EXPECT_EQ(tapped[3 * i + cup].t_s, v.t_s);
      EXPECT_EQ(tapped[3 * i + cup].vacuum_pa, v.vacuum_pa);
    }
    EXPECT_NEAR(payload[i].mass_kg, 1.0f, 1e-5f);
  }
  EXPECT_GT(of_cup(vacuum, 1).back(), of_cup(vacuum, 1).front());
  EXPECT_EQ(rig.vacuum.packages_dropped(), 0u);
  EXPECT_EQ(rig.arm.rtde().packages_dropped(), 0u);
  // Samples are on the cell clock: they end before now, after its start.
  EXPECT_LT(vacuum.back().t_s, rig.clock.now_s());
  EXPECT_GT(vacuum.front().t_s, 0.0);
}

TEST(UrIoVacuum, TheTraceAnalyticsWorkOnItsSamples) {
  FakeUrController fake;
  // 1 V is 8 kPa: H2 (3 kPa) after tau·ln(8/5), H1 (6 kPa) after tau·ln(4).
  constexpr double kTau = 0.05;
  add_ejectors(fake, 1.0, kTau);
  Rig rig(fake);
  TrialRecord record;
  record.start_s = rig.clock.now_s();
  const double on = rig.clock.now_s();
  for (std::size_t cup = 0; cup < 3; ++cup)
    ASSERT_EQ(rig.vacuum.set_valve(cup, true), PortStatus::kOk);
  record.valves_on_s = on;
  std::this_thread::sleep_for(400ms);
  const double lift = rig.clock.now_s();
  record.phases.push_back({Phase::kAttach, on, lift});
  std::this_thread::sleep_for(100ms);
  const double move = rig.clock.now_s();
  record.phases.push_back({Phase::kLift, lift, move});
  constexpr double kLeakVPerS = 1.2;  // 9.6 kPa/s: 96 mbar/s
  fake.inject_leak(0, kLeakVPerS);
  std::this_thread::sleep_for(500ms);
  record.end_s = rig.clock.now_s();
  record.phases.push_back({Phase::kMove, move, record.end_s});
  ASSERT_EQ(rig.vacuum.drain_samples(record.vacuum), PortStatus::kOk);

  const TrialAnalytics a = analyse_traces(record, SignalThresholds{});
  for (std::size_t cup = 0; cup < 3; ++cup) {
    const CupAnalytics& c = a.cups[cup];
    ASSERT_TRUE(c.t0_s && c.t1_s) << cup;
    // The model's times, plus up to a package period, the fake's model step
    // and the write's way to it (generous: a shared machine).
    EXPECT_GT(*c.t0_s, kTau * std::log(8.0 / 5.0) - 0.002) << cup;
    EXPECT_LT(*c.t0_s, kTau * std::log(8.0 / 5.0) + 0.025) << cup;
    EXPECT_GT(*c.t1_s, kTau * std::log(4.0) - 0.002) << cup;
    EXPECT_LT(*c.t1_s, kTau * std::log(4.0) + 0.025) << cup;
    EXPECT_GT(*c.t1_s, *c.t0_s) << cup;
    EXPECT_NEAR(c.equilibrium_pa, 8000.0, 100.0) << cup;
  }
  EXPECT_NEAR(a.cups[0].leak_mbar_per_s, kLeakVPerS * kPaPerVolt / 100.0, 15.0);
  EXPECT_EQ(a.cups[0].leakage, LeakageClass::kLow);
  EXPECT_LT(a.cups[1].leak_mbar_per_s, 2.0);
  EXPECT_EQ(a.cups[2].leakage, LeakageClass::kTight);
}

TEST(UrIoVacuum, ALostLinkIsErrorWithTheReason) {
  FakeUrController fake;
  Rig rig(fake);
  fake.drop_connections();
  std::vector<VacuumSample> samples;
  ASSERT_TRUE(eventually([&] { return rig.vacuum.drain_samples(samples) == PortStatus::kFault; }));
  EXPECT_EQ(rig.vacuum.state(), LifecycleState::kError);
  EXPECT_NE(rig.vacuum.status().message.find("closed the RTDE connection"), std::string::npos)
      << rig.vacuum.status().message;
  EXPECT_EQ(rig.vacuum.set_valve(0, true), PortStatus::kNotActive);
}

TEST(UrIoVacuum, ConfigureNeedsTheArmsLink) {
  FakeUrController fake;
  UrRobotArm arm(fakes::arm_config_for(fake));
  UrIoVacuum vacuum(vacuum_config(), arm);
  EXPECT_THROW(vacuum.configure(), IoError);
  EXPECT_NE(vacuum.status().message.find("configure the robot first"), std::string::npos)
      << vacuum.status().message;
  EXPECT_EQ(vacuum.set_valve(0, true), PortStatus::kNotActive);
  arm.configure();
  vacuum.recover();
  EXPECT_NO_THROW(vacuum.configure());
}

TEST(UrIoVacuum, BadSettingsNameTheirField) {
  const auto field_of = [](const UrIoVacuumConfig& c) {
    try {
      validate(c);
    } catch (const InvalidInput& e) {
      return e.field();
    }
    return std::string("accepted");
  };
  EXPECT_EQ(field_of(vacuum_config()), "accepted");
  UrIoVacuumConfig c = vacuum_config();
  c.blow_off.pop_back();
  EXPECT_EQ(field_of(c), "/blow_off");
  c = vacuum_config();
  c.sensors = {"standard_analog_input0", "standard_analog_input1"};
  EXPECT_EQ(field_of(c), "/sensors");
  c = vacuum_config();
  c.blow_off[1] = 0;  // valve 0's output
  EXPECT_EQ(field_of(c), "/blow_off/1");
  c = vacuum_config();
  c.valves[2] = 16;
  EXPECT_EQ(field_of(c), "/valves/2");
  c = vacuum_config();
  c.sensors[2] = "tool_analog_input1";
  EXPECT_EQ(field_of(c), "/sensors/2");
  c = vacuum_config();
  c.sensors[1] = c.sensors[0];
  EXPECT_EQ(field_of(c), "/sensors/1");
  c = vacuum_config();
  c.volts_to_pa[0] = 0.0;
  EXPECT_EQ(field_of(c), "/volts_to_pa/0");
  c = vacuum_config();
  c.blow_off_s = 0.0;
  EXPECT_EQ(field_of(c), "/blow_off_s");
}

}  // namespace
}  // namespace pickcell::drivers::ur

// The RobotArm port on the fake UR controller: readiness checks that never
// touch the operator's commands, a whole move through waypoints, the payload,
// and the failures mid-move (protective stop, lost link, stop) and the
// control script's watchdog when pickcell goes away.

#include "pickcell/drivers/ur/ur_robot_arm.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <future>
#include <optional>
#include <thread>

#include "eventually.hpp"
#include "fakes/ur/fake_ur_arm_config.hpp"
#include "fakes/ur/fake_ur_controller.hpp"
#include "pickcell/core/errors.hpp"

namespace pickcell::drivers::ur {
namespace {

using fakes::FakeUrController;
using namespace std::chrono_literals;

UrArmConfig arm_config(const FakeUrController& fake) {
  UrArmConfig c = fakes::arm_config_for(fake);
  c.gripper_mass_kg = 0.5;
  return c;
}

Pose at(double x, double y, double z) {
  Pose X = Pose::Identity();
  X.linear() = Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitY()).toRotationMatrix();
  X.translation() = Eigen::Vector3d(x, y, z);
  return X;
}

using test::eventually;

bool sent_forbidden(const FakeUrController& fake) {
  for (const std::string& c : fake.dashboard_commands())
    if (DashboardClient::is_forbidden(c)) return true;
  return false;
}

TEST(UrRobotArm, PosesRoundTripThroughAxisAngle) {
  const Pose X = at(0.1, -0.2, 0.3);
  const Pose back = pose_from_rtde(rtde_from_pose(X));
  EXPECT_TRUE(back.isApprox(X, 1e-12));
  const auto v = rtde_from_pose(Pose::Identity());
  EXPECT_EQ(v, (std::array<double, 6>{}));
}

TEST(UrRobotArm, MovesThroughWaypointsAndEstimatesThePayload) {
  FakeUrController fake;
  fake.set_tcp_force({0.0, 0.0, -(0.5 + 1.2) * 9.80665, 0.0, 0.0, 0.0});
  UrRobotArm arm(arm_config(fake));
  arm.configure();
  arm.activate();
  ASSERT_EQ(fake.scripts().size(), 1u);
  EXPECT_NE(fake.scripts()[0].find("rtde_set_watchdog(\"input_int_register_24\", 10.0"),
            std::string::npos);
  MotionLimits fast;
  fast.speed_m_per_s = 2.0;
  const std::vector<Pose> path{at(0.3, 0.1, 0.4), at(0.35, 0.1, 0.3), at(0.35, 0.0, 0.25)};
  ASSERT_EQ(arm.move_through(path, fast), PortStatus::kOk);
  EXPECT_TRUE(arm.tool_pose().isApprox(path.back(), 1e-9));
  EXPECT_NEAR(arm.payload_kg(), 1.2, 1e-9);
  std::vector<PayloadSample> samples;
  arm.drain_payload(samples);
  ASSERT_FALSE(samples.empty());
  EXPECT_NEAR(samples.back().mass_kg, 1.2f, 1e-5f);
  EXPECT_GE(samples.front().t_s, 0.0);
  EXPECT_EQ(fake.double_registers()[30], 2.0);  // the speed reached the script
  EXPECT_EQ(arm.robot_state(), RobotState::kIdle);
  arm.deactivate();
  EXPECT_EQ(fake.program_state_word(), "STOPPED");
  EXPECT_FALSE(sent_forbidden(fake));
}

TEST(UrRobotArm, AnArmNotReadyIsRefusedWithWhatToDoAtThePendant) {
  FakeUrController fake;
  fake.set_robot_mode(3);  // POWER_OFF
  UrRobotArm off(arm_config(fake));
  EXPECT_THROW(off.configure(), IoError);
  EXPECT_EQ(off.state(), LifecycleState::kError);
  EXPECT_NE(off.status().message.find("power it on and release the brakes at the teach pendant"),
            std::string::npos)
      << off.status().message;
  fake.set_robot_mode(7);
  fake.inject_protective_stop();
  UrRobotArm stopped(arm_config(fake));
  EXPECT_THROW(stopped.configure(), IoError);
  EXPECT_NE(stopped.status().message.find("protective stop"), std::string::npos);
  fake.clear_protective_stop();
  fake.set_remote_control(false);
  UrRobotArm local(arm_config(fake));
  EXPECT_THROW(local.configure(), IoError);
  EXPECT_NE(local.status().message.find("local control"), std::string::npos);
  EXPECT_FALSE(sent_forbidden(fake));
}

TEST(UrRobotArm, AProtectiveStopMidMoveEndsItWithThatStatus) {
  FakeUrController fake;
  UrRobotArm arm(arm_config(fake));
  arm.configure();
  arm.activate();
  MotionLimits slow;
  slow.speed_m_per_s = 0.05;  // 0.5 m: ten seconds, far longer than the test
  auto move =
      std::async(std::launch::async, [&] { return arm.move_through({at(0.8, 0.0, 0.4)}, slow); });
  ASSERT_TRUE(eventually([&] { return arm.robot_state() == RobotState::kMoving; }));
  std::this_thread::sleep_for(20ms);
  fake.inject_protective_stop();
  ASSERT_EQ(move.wait_for(3s), std::future_status::ready);
  EXPECT_EQ(move.get(), PortStatus::kProtectiveStop);
  EXPECT_EQ(arm.safety_stop(), "protective stop");
  EXPECT_EQ(arm.robot_state(), RobotState::kProtectiveStop);
  const auto held = fake.tcp_pose();
  EXPECT_LT(held[0], 0.8);
  std::this_thread::sleep_for(100ms);
  EXPECT_EQ(fake.tcp_pose(), held);  // the stopped arm does not move
  // Nothing pickcell can do clears it; the operator does.
  EXPECT_EQ(arm.move_through({at(0.3, 0.0, 0.4)}, slow), PortStatus::kProtectiveStop);
  EXPECT_FALSE(sent_forbidden(fake));
}

TEST(UrRobotArm, ALostLinkMidMoveIsAFaultAndErrorWithTheReason) {
  FakeUrController fake;
  UrRobotArm arm(arm_config(fake));
  arm.configure();
  arm.activate();
  MotionLimits slow;
  slow.speed_m_per_s = 0.05;
  auto move =
      std::async(std::launch::async, [&] { return arm.move_through({at(0.8, 0.0, 0.4)}, slow); });
  ASSERT_TRUE(eventually([&] { return arm.robot_state() == RobotState::kMoving; }));
  fake.drop_connections();
  ASSERT_EQ(move.wait_for(3s), std::future_status::ready);
  EXPECT_EQ(move.get(), PortStatus::kFault);
  EXPECT_EQ(arm.state(), LifecycleState::kError);
  EXPECT_NE(arm.status().message.find("closed the RTDE connection"), std::string::npos)
      << arm.status().message;
  // Recover and configure again: a new link, and the arm moves again.
  arm.recover();
  arm.configure();
  EXPECT_EQ(arm.state(), LifecycleState::kInactive);
  arm.activate();
  MotionLimits fast;
  fast.speed_m_per_s = 2.0;
  EXPECT_EQ(arm.move_through({at(0.3, 0.0, 0.3)}, fast), PortStatus::kOk);
}

TEST(UrRobotArm, ConfigureAgainAfterAFailedActivate) {
  FakeUrController fake;
  UrArmConfig c = arm_config(fake);
  c.script.port = 1;  // nothing listens: activate fails, the RTDE link stays open
  UrRobotArm arm(c);
  arm.configure();
  EXPECT_THROW(arm.activate(), IoError);
  EXPECT_EQ(arm.state(), LifecycleState::kError);
  arm.recover();
  EXPECT_NO_THROW(arm.configure());
}

TEST(UrRobotArm, DeactivateAndActivateAgainStreamsAndMoves) {
  FakeUrController fake;
  UrRobotArm arm(arm_config(fake));
  arm.configure();
  arm.activate();
  arm.deactivate();
  EXPECT_EQ(fake.program_state_word(), "STOPPED");
  arm.activate();
  EXPECT_EQ(fake.scripts().size(), 2u);
  MotionLimits fast;
  fast.speed_m_per_s = 2.0;
  EXPECT_EQ(arm.move_through({at(0.3, 0.1, 0.35)}, fast), PortStatus::kOk);
  EXPECT_TRUE(arm.tool_pose().isApprox(at(0.3, 0.1, 0.35), 1e-9));
}

TEST(UrRobotArm, StopEndsAMoveAndHoldsThePose) {
  FakeUrController fake;
  UrRobotArm arm(arm_config(fake));
  arm.configure();
  arm.activate();
  MotionLimits slow;
  slow.speed_m_per_s = 0.05;
  auto move =
      std::async(std::launch::async, [&] { return arm.move_through({at(0.8, 0.0, 0.4)}, slow); });
  ASSERT_TRUE(eventually([&] { return arm.robot_state() == RobotState::kMoving; }));
  std::this_thread::sleep_for(20ms);
  arm.stop();
  ASSERT_EQ(move.wait_for(3s), std::future_status::ready);
  EXPECT_EQ(move.get(), PortStatus::kStopped);
  // Still moving, 200 ms would be 10 mm; held, it drifts at most the few
  // milliseconds until the hold command lands.
  const double x = fake.tcp_pose()[0];
  std::this_thread::sleep_for(200ms);
  EXPECT_NEAR(fake.tcp_pose()[0], x, 0.001);
}

TEST(UrRobotArm, TheWatchdogStopsTheScriptWhenPickcellGoesAway) {
  FakeUrController fake;
  {
    UrRobotArm arm(arm_config(fake));
    arm.configure();
    arm.activate();
    MotionLimits fast;
    fast.speed_m_per_s = 2.0;
    ASSERT_EQ(arm.move_through({at(0.3, 0.1, 0.4)}, fast), PortStatus::kOk);
    std::this_thread::sleep_for(300ms);  // fed all along: still playing
    EXPECT_EQ(fake.program_state_word(), "PLAYING");
    EXPECT_EQ(fake.watchdog_fired(), 0);
  }  // gone without deactivate, as a killed server
  ASSERT_TRUE(eventually([&] { return fake.watchdog_fired() == 1; }));
  EXPECT_EQ(fake.program_state_word(), "STOPPED");
  EXPECT_FALSE(sent_forbidden(fake));
}

TEST(UrRobotArm, OnePickIsOneCommandTheScriptRunsWithItsVacuumOutput) {
  FakeUrController fake;
  UrRobotArm arm(arm_config(fake));
  arm.configure();
  arm.activate();
  ASSERT_NE(fake.scripts()[0].find("set_configurable_digital_out(n - 8, on)"), std::string::npos);
  // Every package, to see the vacuum output while the script runs the pick.
  const auto states = arm.rtde().add_consumer();
  UrPickCommand pick;
  pick.approach = at(0.4, 0.1, 0.35);
  pick.grasp = at(0.4, 0.1, 0.3);
  pick.lift = at(0.4, 0.1, 0.4);
  pick.place = at(0.2, -0.2, 0.4);
  pick.vacuum_output = 10;  // configurable output 2
  pick.limits.speed_m_per_s = 2.0;
  std::vector<UrPickPhase> phases;
  const std::uint64_t commands_before = fake.int_registers()[24];
  EXPECT_EQ(arm.command_level(), CommandLevel::kPrimitive);  // nothing sent yet: the default
  ASSERT_EQ(arm.pick(pick, [&](UrPickPhase p) { phases.push_back(p); }), PortStatus::kOk);
  // The port says how it is driven: one command ran the whole pick.
  EXPECT_EQ(arm.command_level(), CommandLevel::kOperational);
  EXPECT_EQ(phases, (std::vector<UrPickPhase>{UrPickPhase::kApproach, UrPickPhase::kGrasp,
                                              UrPickPhase::kLift, UrPickPhase::kPlace}));
  EXPECT_EQ(fake.int_registers()[24],
            static_cast<std::int32_t>(commands_before + 1));  // one command
  EXPECT_EQ(fake.int_registers()[26], 10);
  EXPECT_TRUE(arm.tool_pose().isApprox(pick.place, 1e-9));
  EXPECT_EQ(arm.pick_phase(), UrPickPhase::kNone);
  std::vector<UrState> seen;
  arm.rtde().drain(states, seen);
  ASSERT_FALSE(seen.empty());
  bool vacuum_during_lift = false, vacuum_before_grasp = false;
  for (const UrState& s : seen) {
    const bool on = (s.digital_output_bits >> 10) & 1u;
    if (s.phase_register == 3 && on) vacuum_during_lift = true;
    if (s.phase_register == 1 && on) vacuum_before_grasp = true;
  }
  EXPECT_TRUE(vacuum_during_lift);
  EXPECT_FALSE(vacuum_before_grasp);
  EXPECT_EQ(fake.digital_outputs(), 0u);  // released at the place
  // A primitive move after it is a move again, not a second pick.
  MotionLimits fast;
  fast.speed_m_per_s = 2.0;
  ASSERT_EQ(arm.move_through({at(0.3, 0.0, 0.4)}, fast), PortStatus::kOk);
  EXPECT_EQ(arm.command_level(), CommandLevel::kPrimitive);
  EXPECT_EQ(fake.int_registers()[25], 0);
  EXPECT_TRUE(arm.tool_pose().isApprox(at(0.3, 0.0, 0.4), 1e-9));
  EXPECT_THROW(
      {
        UrPickCommand bad = pick;
        bad.vacuum_output = 16;
        arm.pick(bad);
      },
      InvalidInput);
}

TEST(UrRobotArm, APickDwellsAtTheGraspWithTheVacuumOnBeforeTheLift) {
  FakeUrController fake;
  UrRobotArm arm(arm_config(fake));
  arm.configure();
  arm.activate();
  ASSERT_NE(fake.scripts()[0].find("sleep(reg(44))"), std::string::npos);
  const auto states = arm.rtde().add_consumer();
  UrPickCommand pick;
  // Millimetres apart at 2 m/s: without the dwell the grasp lasts a few ms.
  pick.approach = at(0.3, 0.0, 0.399);
  pick.grasp = at(0.3, 0.0, 0.398);
  pick.lift = at(0.3, 0.0, 0.399);
  pick.place = at(0.3, 0.0, 0.4);
  pick.vacuum_output = 1;
  pick.grasp_dwell_s = 0.4;
  pick.limits.speed_m_per_s = 2.0;
  using Steady = std::chrono::steady_clock;
  // The segments after the grasp last a few ms: a package at the RTDE rate
  // may show the lift or only the place, so the dwell ends at whichever the
  // arm sees first.
  std::optional<Steady::time_point> grasp_at, after_grasp_at;
  ASSERT_EQ(arm.pick(pick,
                     [&](UrPickPhase p) {
                       if (p == UrPickPhase::kGrasp) grasp_at = Steady::now();
                       if (p != UrPickPhase::kGrasp && grasp_at && !after_grasp_at)
                         after_grasp_at = Steady::now();
                     }),
            PortStatus::kOk);
  ASSERT_TRUE(grasp_at && after_grasp_at);
  // Each phase is seen up to a package late (4 ms at 250 Hz); without the
  // dwell this is a few ms.
  EXPECT_GE(std::chrono::duration<double>(*after_grasp_at - *grasp_at).count(), 0.4 - 0.02);
  // The dwell is spent at the grasp with the output on.
  std::vector<UrState> seen;
  arm.rtde().drain(states, seen);
  int dwelling = 0;
  for (const UrState& s : seen)
    if (s.phase_register == 2 && ((s.digital_output_bits >> 1) & 1u) &&
        std::abs(s.actual_tcp_pose[2] - 0.398) < 1e-9)
      ++dwelling;
  EXPECT_GT(dwelling, 10);
  EXPECT_THROW(
      {
        UrPickCommand bad = pick;
        bad.grasp_dwell_s = -0.1;
        arm.pick(bad);
      },
      InvalidInput);
}

TEST(UrRobotArm, AProtectiveStopMidPickEndsItWithThatStatus) {
  FakeUrController fake;
  UrRobotArm arm(arm_config(fake));
  arm.configure();
  arm.activate();
  UrPickCommand pick;
  // From the fake's start at (0.3, 0, 0.4): 40 mm to the place, then 0.5 m at
  // 0.05 m/s, far longer than the test.
  pick.approach = at(0.3, 0.0, 0.39);
  pick.grasp = at(0.3, 0.0, 0.38);
  pick.lift = at(0.3, 0.0, 0.4);
  pick.place = at(0.8, 0.0, 0.4);
  pick.limits.speed_m_per_s = 0.05;
  auto run = std::async(std::launch::async, [&] { return arm.pick(pick); });
  ASSERT_TRUE(eventually([&] { return arm.pick_phase() == UrPickPhase::kPlace; }));
  fake.inject_protective_stop();
  ASSERT_EQ(run.wait_for(3s), std::future_status::ready);
  EXPECT_EQ(run.get(), PortStatus::kProtectiveStop);
  EXPECT_EQ(arm.safety_stop(), "protective stop");
  EXPECT_LT(fake.tcp_pose()[0], 0.8);
}

}  // namespace
}  // namespace pickcell::drivers::ur

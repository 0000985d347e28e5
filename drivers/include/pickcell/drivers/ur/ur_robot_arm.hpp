#pragma once
// The RobotArm port on a Universal Robots arm: RTDE for the state and the
// commands, the dashboard to check (and stop) the program, the script port for
// pickcell's control script.
//
// configure() connects the dashboard and RTDE and checks the arm is ready:
// running (powered, brakes released), safety normal, in remote control. It
// never powers the arm on, releases brakes or unlocks a stop: when the arm is
// not ready, configure throws and says what to do at the teach pendant.
// activate() starts the stream and sends the control script; move_through()
// sends one register command per waypoint and waits for the script's progress
// (the primitive level); pick() sends a whole pick as one command (the
// operational level).
// A protective, safeguard or emergency stop ends move_through with
// kProtectiveStop (safety_stop() names it); a lost RTDE link puts the
// component in Error with the reason.
//
// Destroying an active arm without deactivate() sends nothing: the RTDE feed
// just ends, and the control script's watchdog stops the program, exactly as
// when the server is killed. deactivate() stops it through the dashboard.

#include <atomic>
#include <chrono>
#include <functional>
#include <memory>
#include <mutex>
#include <string>

#include "pickcell/core/ports/robot_arm.hpp"
#include "pickcell/drivers/ur/dashboard_client.hpp"
#include "pickcell/drivers/ur/rtde_client.hpp"
#include "pickcell/drivers/ur/script_sender.hpp"

namespace pickcell::drivers::ur {

struct UrArmConfig {
  /// The control script's registers: a pick needs 3 ints and 21 doubles.
  RtdeConfig rtde = [] {
    RtdeConfig r;
    r.double_registers = 21;
    return r;
  }();
  DashboardConfig dashboard;
  ScriptConfig script;
  double gripper_mass_kg = 0.0;        ///< subtracted from the payload estimate
  double watchdog_hz = 10.0;           ///< the script stops below this command feed
  double position_tolerance_m = 1e-4;  ///< the TCP reached its target
  double move_timeout_s = 30.0;        ///< per waypoint
  double start_timeout_s = 3.0;        ///< for the script to be playing after activate()
};

/// Throws InvalidInput naming the field (JSON pointer below the device) of the
/// first bad setting: the RTDE, dashboard and script settings' own checks,
/// then the arm's.
void validate(const UrArmConfig& config);
void validate(const DashboardConfig& config);
void validate(const ScriptConfig& config);

/// One whole pick, run by the control script (the operational command level):
/// approach, grasp, switch the vacuum output on, dwell while the seal builds,
/// lift, place, switch it off.
struct UrPickCommand {
  Pose approach = Pose::Identity();  ///< its position; the grasp's orientation
  Pose grasp = Pose::Identity();
  Pose lift = Pose::Identity();  ///< its position; the grasp's orientation
  Pose place = Pose::Identity();
  int vacuum_output = 0;  ///< digital output 0..15, on at the grasp, off at the place
  /// At the grasp with the vacuum on, before the lift: the cups' evacuation
  /// time (the meat cell's ~0.1-0.3 s). [0, 10] s.
  double grasp_dwell_s = 0.0;
  MotionLimits limits;
};

/// The phase of a pick the control script reports (output_int_register_25).
enum class UrPickPhase { kNone = 0, kApproach = 1, kGrasp = 2, kLift = 3, kPlace = 4 };

class UrRobotArm : public RobotArm {
 public:
  /// Time-stamps samples in seconds since construction (a SteadyCellClock made
  /// now). Throws InvalidInput (validate()).
  explicit UrRobotArm(UrArmConfig config, std::string name = "robot");
  /// Time-stamps samples on the cell clock `now_s`, which must tick with the
  /// steady clock (SteadyCellClock does): it is read once, here, to align the
  /// two, so every consumer of a package gets the same time for it.
  UrRobotArm(UrArmConfig config, std::function<double()> now_s, std::string name = "robot");
  ~UrRobotArm() override;

  PortStatus move_through(const std::vector<Pose>& X_base_tool,
                          const MotionLimits& limits) override;
  Pose tool_pose() const override;
  /// The tool force along the base z over g, minus the gripper: UR's
  /// actual_TCP_force is the wrench the tool exerts, so a held payload pulls
  /// along -z.
  double payload_kg() const override;
  void drain_payload(std::vector<PayloadSample>& out) override;
  void stop() override;
  RobotState robot_state() const override;

  /// One whole pick as one command: the script runs the four segments and
  /// the vacuum output, and reports the phase; this waits until it is done,
  /// calling `on_phase` (on this thread) for each phase it sees. Ends as
  /// move_through() does: kProtectiveStop, kStopped, kTimeout (after four
  /// times move_timeout_s), kFault with Error on a lost link. Throws InvalidInput for
  /// an output outside 0..15.
  PortStatus pick(const UrPickCommand& command,
                  const std::function<void(UrPickPhase)>& on_phase = {});
  /// The phase the script reports now.
  UrPickPhase pick_phase() const;

  /// The safety stop in force, in plain words ("protective stop"), or empty.
  std::string safety_stop() const override;
  /// Primitive after move_through (a move per waypoint), operational after
  /// pick (the script runs the whole pick from one command).
  CommandLevel command_level() const override { return level_.load(); }
  /// The RTDE client (for `drivers check` and the ur-io vacuum, which adds
  /// its own consumer of the stream and writes the digital outputs).
  const RtdeClient& rtde() const { return rtde_; }
  RtdeClient& rtde() { return rtde_; }
  const UrArmConfig& config() const { return config_; }
  /// A package's arrival on the cell clock.
  double cell_time_s(std::chrono::steady_clock::time_point arrival) const;

 protected:
  void on_configure() override;
  void on_activate() override;
  void on_deactivate() override;

 private:
  /// kOk while moving is allowed; otherwise why not.
  PortStatus check_state();
  UrArmConfig config_;
  double cell_minus_steady_s_ = 0.0;  ///< cell time minus steady time, in s
  RtdeClient rtde_;
  DashboardClient dashboard_;
  std::atomic<bool> stop_{false};
  std::atomic<bool> moving_{false};
  std::atomic<std::int32_t> sequence_{0};
  std::atomic<CommandLevel> level_{CommandLevel::kPrimitive};
  std::mutex drain_mutex_;
};

/// The pose of an RTDE vector (x, y, z, rx, ry, rz; axis-angle), and back.
Pose pose_from_rtde(const std::array<double, 6>& v);
std::array<double, 6> rtde_from_pose(const Pose& X);

}  // namespace pickcell::drivers::ur

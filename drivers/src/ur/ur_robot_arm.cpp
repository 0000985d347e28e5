#include "pickcell/drivers/ur/ur_robot_arm.hpp"

#include <chrono>
#include <cmath>
#include <thread>

#include "control_script.hpp"
#include "pickcell/core/errors.hpp"

namespace pickcell::drivers::ur {
namespace {

constexpr double kG = 9.80665;
using Clock = std::chrono::steady_clock;

bool safety_stopped(std::int32_t mode) {
  switch (static_cast<UrSafetyMode>(mode)) {
    case UrSafetyMode::kNormal:
    case UrSafetyMode::kReduced:
      return false;
    default:
      return true;
  }
}

std::string safety_words(std::int32_t mode) {
  switch (static_cast<UrSafetyMode>(mode)) {
    case UrSafetyMode::kNormal:
    case UrSafetyMode::kReduced:
      return {};
    case UrSafetyMode::kProtectiveStop:
      return "protective stop";
    case UrSafetyMode::kSafeguardStop:
    case UrSafetyMode::kAutomaticModeSafeguardStop:
      return "safeguard stop";
    case UrSafetyMode::kSystemEmergencyStop:
    case UrSafetyMode::kRobotEmergencyStop:
      return "emergency stop";
    case UrSafetyMode::kSystemThreePositionEnablingStop:
      return "three-position enabling stop";
    case UrSafetyMode::kRecovery:
      return "recovery mode";
    case UrSafetyMode::kViolation:
      return "safety violation";
    case UrSafetyMode::kFault:
      return "safety fault";
    default:
      return "safety mode " + std::to_string(mode);
  }
}

double steady_s(Clock::time_point t) {
  return std::chrono::duration<double>(t.time_since_epoch()).count();
}

/// A SteadyCellClock started now.
std::function<double()> steady_since_now() {
  return [start = Clock::now()] {
    return std::chrono::duration<double>(Clock::now() - start).count();
  };
}

}  // namespace

namespace {

/// A TCP link's settings: the host, its port and reply timeout, named by the
/// config's fields (`<link>_port`, `<link>_timeout_s`).
void validate_link(const std::string& host, int port, double timeout_s, const std::string& link) {
  if (host.empty()) throw InvalidInput("the robot's host is empty", "/host");
  if (port < 1 || port > 65535)
    throw InvalidInput(link + "_port must be 1..65535", "/" + link + "_port");
  if (!(timeout_s > 0.0 && timeout_s <= 60.0))
    throw InvalidInput(link + "_timeout_s must be in (0, 60]", "/" + link + "_timeout_s");
}

}  // namespace

void validate(const DashboardConfig& c) { validate_link(c.host, c.port, c.timeout_s, "dashboard"); }

void validate(const ScriptConfig& c) { validate_link(c.host, c.port, c.timeout_s, "script"); }

void validate(const UrArmConfig& c) {
  validate(c.rtde);
  validate(c.dashboard);
  validate(c.script);
  if (c.rtde.int_registers < kPickIntRegisters || c.rtde.double_registers < kPickDoubleRegisters)
    throw InvalidInput("the control script needs 3 int and 21 double registers", "/int_registers");
  if (!(c.gripper_mass_kg >= 0.0 && c.gripper_mass_kg < 50.0))
    throw InvalidInput("gripper_mass_kg must be in [0, 50)", "/gripper_mass_kg");
  if (!(c.watchdog_hz >= 1.0 && c.watchdog_hz <= c.rtde.frequency_hz / 2.0))
    throw InvalidInput("watchdog_hz must be in [1, frequency_hz / 2]", "/watchdog_hz");
  if (!(c.position_tolerance_m > 0.0 && c.position_tolerance_m <= 0.1))
    throw InvalidInput("position_tolerance_m must be in (0, 0.1]", "/position_tolerance_m");
  if (!(c.move_timeout_s > 0.0 && c.move_timeout_s <= 600.0))
    throw InvalidInput("move_timeout_s must be in (0, 600]", "/move_timeout_s");
  if (!(c.start_timeout_s > 0.0 && c.start_timeout_s <= 60.0))
    throw InvalidInput("start_timeout_s must be in (0, 60]", "/start_timeout_s");
}

Pose pose_from_rtde(const std::array<double, 6>& v) {
  Pose X = Pose::Identity();
  X.translation() = Eigen::Vector3d(v[0], v[1], v[2]);
  const Eigen::Vector3d r(v[3], v[4], v[5]);
  const double angle = r.norm();
  if (angle > 1e-12) X.linear() = Eigen::AngleAxisd(angle, r / angle).toRotationMatrix();
  return X;
}

std::array<double, 6> rtde_from_pose(const Pose& X) {
  const Eigen::AngleAxisd aa(X.rotation());
  const Eigen::Vector3d r = aa.axis() * aa.angle();
  const Eigen::Vector3d t = X.translation();
  return {t.x(), t.y(), t.z(), r.x(), r.y(), r.z()};
}

UrRobotArm::UrRobotArm(UrArmConfig config, std::string name)
    : UrRobotArm(std::move(config), steady_since_now(), std::move(name)) {}

UrRobotArm::UrRobotArm(UrArmConfig config, std::function<double()> now_s, std::string name)
    : RobotArm(std::move(name)),
      config_((validate(config), std::move(config))),
      rtde_(config_.rtde),
      dashboard_(config_.dashboard) {
  if (!now_s) now_s = steady_since_now();
  cell_minus_steady_s_ = now_s() - steady_s(Clock::now());
}

double UrRobotArm::cell_time_s(Clock::time_point arrival) const {
  return steady_s(arrival) + cell_minus_steady_s_;
}

UrRobotArm::~UrRobotArm() = default;

void UrRobotArm::on_configure() {
  dashboard_.connect();
  const DashboardRobotMode mode = dashboard_.robot_mode();
  if (mode != DashboardRobotMode::kRunning)
    throw IoError("the arm is " + std::string(to_string(mode)) +
                  ": power it on and release the brakes at the teach pendant");
  const DashboardSafetyStatus safety = dashboard_.safety_status();
  if (safety != DashboardSafetyStatus::kNormal && safety != DashboardSafetyStatus::kReduced)
    throw IoError("the arm is in " + std::string(plain_words(safety)) +
                  ": clear it at the teach pendant after inspecting the cell");
  if (!dashboard_.is_in_remote_control())
    throw IoError("the arm is in local control: switch it to remote control at the teach pendant");
  // After recover(), a link that did not fail (a failed activate) is still open.
  rtde_.disconnect();
  rtde_.connect();
}

void UrRobotArm::on_activate() {
  rtde_.start();
  // The arm holds where it is until the first command: the image starts at the
  // current pose with sequence 0.
  sequence_ = 0;
  send_urscript(config_.script, control_script(config_.watchdog_hz));
  // Only a package that arrived after the script was sent says it plays: the
  // latest one may be from before a deactivate, with the old program running.
  const auto sent = Clock::now();
  const auto deadline = Clock::now() + std::chrono::duration<double>(config_.start_timeout_s);
  while (Clock::now() < deadline) {
    const auto s = rtde_.latest();
    if (s && s->arrival > sent && (s->robot_status_bits & kRobotProgramRunningBit)) {
      // The script's watchdog runs from its start, not from the first move:
      // feed it now with a command image that has no target (sequence 0),
      // which the link repeats with every package until the first move.
      const std::array<double, 6>& v = s->actual_tcp_pose;
      rtde_.write_registers({0, kMoveCommand}, {v[0], v[1], v[2], v[3], v[4], v[5], 0.25, 1.0});
      return;
    }
    if (rtde_.lost()) throw IoError(rtde_.lost_reason());
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  throw IoError("the control script did not start within " +
                std::to_string(config_.start_timeout_s) + " s");
}

void UrRobotArm::on_deactivate() {
  stop();
  try {
    dashboard_.stop();
  } catch (const IoError&) {
    // The watchdog stops the script anyway once the feed ends.
  }
  rtde_.pause();
}

PortStatus UrRobotArm::check_state() {
  if (rtde_.lost()) {
    fail("RTDE link lost: " + rtde_.lost_reason());
    return PortStatus::kFault;
  }
  const auto s = rtde_.latest();
  if (!s) return PortStatus::kTimeout;
  if (safety_stopped(s->safety_mode)) return PortStatus::kProtectiveStop;
  if (!(s->robot_status_bits & kRobotProgramRunningBit)) return PortStatus::kFault;
  return PortStatus::kOk;
}

namespace {

/// Says the arm is moving until the call that moves it returns, however it returns.
class MovingFlag {
 public:
  explicit MovingFlag(std::atomic<bool>& moving) : moving_(moving) { moving_ = true; }
  ~MovingFlag() { moving_ = false; }
  MovingFlag(const MovingFlag&) = delete;
  MovingFlag& operator=(const MovingFlag&) = delete;

 private:
  std::atomic<bool>& moving_;
};

}  // namespace

PortStatus UrRobotArm::move_through(const std::vector<Pose>& X_base_tool,
                                    const MotionLimits& limits) {
  if (!active()) return PortStatus::kNotActive;
  level_ = CommandLevel::kPrimitive;
  stop_ = false;
  const MovingFlag moving(moving_);
  for (const Pose& X : X_base_tool) {
    if (const PortStatus s = check_state(); s != PortStatus::kOk) return s;
    const std::array<double, 6> v = rtde_from_pose(X);
    const std::int32_t seq = ++sequence_;
    const PortStatus w = rtde_.write_registers(
        {seq, kMoveCommand},
        {v[0], v[1], v[2], v[3], v[4], v[5], limits.speed_m_per_s, limits.acceleration_m_per_s2});
    if (w != PortStatus::kOk) return check_state() == PortStatus::kFault ? PortStatus::kFault : w;
    const auto deadline = Clock::now() + std::chrono::duration<double>(config_.move_timeout_s);
    while (true) {
      if (stop_) return PortStatus::kStopped;
      if (const PortStatus s = check_state(); s != PortStatus::kOk) return s;
      const auto st = rtde_.latest();
      if (st && st->progress_register == seq) break;
      if (Clock::now() > deadline) return PortStatus::kTimeout;
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
  }
  return PortStatus::kOk;
}

Pose UrRobotArm::tool_pose() const {
  const auto s = rtde_.latest();
  return s ? pose_from_rtde(s->actual_tcp_pose) : Pose::Identity();
}

double UrRobotArm::payload_kg() const {
  const auto s = rtde_.latest();
  if (!s) return 0.0;
  return std::max(0.0, -s->actual_tcp_force[2] / kG - config_.gripper_mass_kg);
}

void UrRobotArm::drain_payload(std::vector<PayloadSample>& out) {
  std::lock_guard lock(drain_mutex_);
  std::vector<UrState> states;
  rtde_.drain(states);
  for (const UrState& s : states)
    out.push_back(
        {cell_time_s(s.arrival),
         static_cast<float>(std::max(0.0, -s.actual_tcp_force[2] / kG - config_.gripper_mass_kg))});
}

void UrRobotArm::stop() {
  stop_ = true;
  // Hold where the arm is now: a new command whose target is the current pose.
  if (!active()) return;
  const auto s = rtde_.latest();
  if (!s) return;
  const std::array<double, 6>& v = s->actual_tcp_pose;
  rtde_.write_registers({++sequence_, kMoveCommand},
                        {v[0], v[1], v[2], v[3], v[4], v[5], 0.25, 1.0});
}

PortStatus UrRobotArm::pick(const UrPickCommand& c,
                            const std::function<void(UrPickPhase)>& on_phase) {
  if (c.vacuum_output < 0 || c.vacuum_output > 15)
    throw InvalidInput("the vacuum output must be 0..15", "/vacuum_output");
  if (!(c.grasp_dwell_s >= 0.0 && c.grasp_dwell_s <= 10.0))
    throw InvalidInput("the grasp dwell must be in [0, 10] s", "/grasp_dwell_s");
  if (!active()) return PortStatus::kNotActive;
  level_ = CommandLevel::kOperational;
  stop_ = false;
  const MovingFlag moving(moving_);
  if (const PortStatus s = check_state(); s != PortStatus::kOk) return s;
  const std::array<double, 6> g = rtde_from_pose(c.grasp);
  const std::array<double, 6> p = rtde_from_pose(c.place);
  const Vec3 a = c.approach.translation();
  const Vec3 l = c.lift.translation();
  const std::int32_t seq = ++sequence_;
  const PortStatus w =
      rtde_.write_registers({seq, kPickCommand, c.vacuum_output}, {g[0],
                                                                   g[1],
                                                                   g[2],
                                                                   g[3],
                                                                   g[4],
                                                                   g[5],
                                                                   c.limits.speed_m_per_s,
                                                                   c.limits.acceleration_m_per_s2,
                                                                   a.x(),
                                                                   a.y(),
                                                                   a.z(),
                                                                   l.x(),
                                                                   l.y(),
                                                                   l.z(),
                                                                   p[0],
                                                                   p[1],
                                                                   p[2],
                                                                   p[3],
                                                                   p[4],
                                                                   p[5],
                                                                   c.grasp_dwell_s});
  if (w != PortStatus::kOk) return check_state() == PortStatus::kFault ? PortStatus::kFault : w;
  // Four segments, each with its own timeout, and the dwell.
  const auto deadline =
      Clock::now() + std::chrono::duration<double>(4.0 * config_.move_timeout_s + c.grasp_dwell_s);
  UrPickPhase seen = UrPickPhase::kNone;
  while (true) {
    if (stop_) return PortStatus::kStopped;
    if (const PortStatus s = check_state(); s != PortStatus::kOk) return s;
    const auto st = rtde_.latest();
    if (st) {
      const auto phase = static_cast<UrPickPhase>(st->phase_register);
      if (phase != seen && phase != UrPickPhase::kNone) {
        seen = phase;
        if (on_phase) on_phase(phase);
      }
      if (st->progress_register == seq) return PortStatus::kOk;
    }
    if (Clock::now() > deadline) return PortStatus::kTimeout;
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
}

UrPickPhase UrRobotArm::pick_phase() const {
  const auto s = rtde_.latest();
  if (!s || s->phase_register < 0 || s->phase_register > 4) return UrPickPhase::kNone;
  return static_cast<UrPickPhase>(s->phase_register);
}

RobotState UrRobotArm::robot_state() const {
  if (state() == LifecycleState::kError || rtde_.lost()) return RobotState::kFault;
  const auto s = rtde_.latest();
  if (s && safety_stopped(s->safety_mode)) return RobotState::kProtectiveStop;
  return moving_ ? RobotState::kMoving : RobotState::kIdle;
}

std::string UrRobotArm::safety_stop() const {
  const auto s = rtde_.latest();
  return s ? safety_words(s->safety_mode) : std::string{};
}

}  // namespace pickcell::drivers::ur

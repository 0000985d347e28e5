#pragma once
// Port: the robot arm that carries the gripper.

#include <string>
#include <vector>

#include "pickcell/core/geometry.hpp"
#include "pickcell/core/ports/command_level.hpp"
#include "pickcell/core/ports/lifecycle.hpp"

namespace pickcell {

/// Cartesian limits of one motion (tool centre point).
struct MotionLimits {
  double speed_m_per_s = 0.5;
  double acceleration_m_per_s2 = 2.0;
  double angular_speed_rad_per_s = 1.5;
  double angular_acceleration_rad_per_s2 = 6.0;
};

/// The robot's own state, beside the component lifecycle.
enum class RobotState { kIdle, kMoving, kProtectiveStop, kFault };

/// One reading of the arm's payload estimate (from its joint torques or a
/// wrist force sensor).
struct PayloadSample {
  double t_s = 0.0;
  float mass_kg = 0.0f;
};

/// A 6-DOF arm moving the tool through Cartesian waypoints.
class RobotArm : public Component {
 public:
  using Component::Component;

  /// Moves the tool through the waypoints (tool poses in the robot base frame)
  /// under the limits, returning when the last is reached, or early on a stop,
  /// a protective stop or a fault.
  virtual PortStatus move_through(const std::vector<Pose>& X_base_tool,
                                  const MotionLimits& limits) = 0;
  /// The tool's pose in the base frame now.
  virtual Pose tool_pose() const = 0;
  /// The mass the arm attributes to the payload now (kg).
  virtual double payload_kg() const = 0;
  /// Moves every payload reading taken since the last call into `out` (appending).
  virtual void drain_payload(std::vector<PayloadSample>& out) = 0;
  /// Stops motion at once (controlled deceleration); move_through returns kStopped.
  virtual void stop() = 0;
  virtual RobotState robot_state() const = 0;
  /// The safety stop the robot's own controller holds it in, in plain words
  /// ("protective stop", "safeguard stop", "emergency stop"), or empty. The
  /// controller owns it: only the operator clears it. A robot without such a
  /// controller (the sim) reports none.
  virtual std::string safety_stop() const { return {}; }
  /// The level of host control of the last command: primitive when each
  /// motion segment is a command (move_through), operational when one
  /// command runs a whole pick (a driver's own pick, e.g. the UR's).
  virtual CommandLevel command_level() const { return CommandLevel::kPrimitive; }
};

}  // namespace pickcell

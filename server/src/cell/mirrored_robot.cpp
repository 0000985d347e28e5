#include "pickcell/server/cell/mirrored_robot.hpp"

namespace pickcell::server {
namespace {

int severity(RobotState state) {
  switch (state) {
    case RobotState::kIdle:
      return 0;
    case RobotState::kMoving:
      return 1;
    case RobotState::kProtectiveStop:
      return 2;
    case RobotState::kFault:
      return 3;
  }
  return 3;
}

}  // namespace

MirroredRobot::MirroredRobot(RobotArm& real, RobotArm& sim, sim::SimPacer& pacer, double speed,
                             bool payload_from_sim)
    : RobotArm(real.name()),
      real_(real),
      sim_(sim),
      pacer_(pacer),
      speed_(speed),
      payload_from_sim_(payload_from_sim) {
  // Its own lifecycle is a pass-through: the runtime drives the real arm's,
  // and a real arm that is not active answers every move itself.
  configure();
  activate();
}

PortStatus MirroredRobot::move_through(const std::vector<Pose>& X_base_tool,
                                       const MotionLimits& limits) {
  const PortStatus real = real_.move_through(X_base_tool, limits);
  if (real != PortStatus::kOk) return real;
  pacer_.set_speed(0.0);
  const PortStatus sim = sim_.move_through(X_base_tool, limits);
  pacer_.set_speed(speed_);
  return sim;
}

double MirroredRobot::payload_kg() const {
  return payload_from_sim_ ? sim_.payload_kg() : real_.payload_kg();
}

void MirroredRobot::drain_payload(std::vector<PayloadSample>& out) {
  dropped_.clear();
  real_.drain_payload(payload_from_sim_ ? dropped_ : out);
  sim_.drain_payload(payload_from_sim_ ? out : dropped_);
}

void MirroredRobot::stop() {
  real_.stop();
  sim_.stop();
}

RobotState MirroredRobot::robot_state() const {
  const RobotState real = real_.robot_state();
  const RobotState sim = sim_.robot_state();
  return severity(sim) > severity(real) ? sim : real;
}

}  // namespace pickcell::server

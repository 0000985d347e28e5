#pragma once
// A real arm in a cell whose vacuum or camera is simulated: the real arm moves
// first, and when it has reached the waypoints the sim arm follows them, at
// once (unpaced: the real move already took the real time), so that the
// simulated world stays where the real arm is: the sim cups seal on the sim
// piece, the sim camera sees the box the real arm emptied. The real arm does a
// dry run over the simulated box.
//
// The pose is the real arm's; the state the worse of the two; the payload is
// the twin's that holds the piece: the sim's when the vacuum is simulated,
// else the real arm's. A move the real arm does not finish is not followed.

#include "pickcell/core/ports/robot_arm.hpp"
#include "pickcell/drivers/sim/sim_pacer.hpp"

namespace pickcell::server {

class MirroredRobot final : public RobotArm {
 public:
  /// `pacer` paces `sim`; it runs unpaced while the sim follows and is set
  /// back to `speed` after. All three must outlive this.
  MirroredRobot(RobotArm& real, RobotArm& sim, sim::SimPacer& pacer, double speed,
                bool payload_from_sim);

  PortStatus move_through(const std::vector<Pose>& X_base_tool,
                          const MotionLimits& limits) override;
  Pose tool_pose() const override { return real_.tool_pose(); }
  double payload_kg() const override;
  void drain_payload(std::vector<PayloadSample>& out) override;
  void stop() override;
  RobotState robot_state() const override;
  std::string safety_stop() const override { return real_.safety_stop(); }
  CommandLevel command_level() const override { return real_.command_level(); }

 private:
  RobotArm& real_;
  RobotArm& sim_;
  sim::SimPacer& pacer_;
  double speed_;
  bool payload_from_sim_;
  std::vector<PayloadSample> dropped_;  ///< the other twin's readings, drained and dropped
};

}  // namespace pickcell::server

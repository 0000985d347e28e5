#pragma once
// A cup pressed on a board on a moving belt (the mechanism the PCB paper
// suspects behind its belt null result, section V). The belt pulls the board
// by friction under its weight and the cup's push; the cup holds it by
// friction under its push and the suction. If the cup holds, the belt slides
// under a board that stays put, and its drag, acting at the board's centroid,
// turns the board about the cup when that torque beats the cup's grip. If the
// belt wins, the board rides on and the cup slides over it. Either way the
// board is no longer where the belt's encoder says.

#include "pickcell/core/geometry.hpp"
#include "pickcell/drivers/sim/pcb/chamber_seal.hpp"

namespace pickcell::sim::pcb {

/// A board's pose in the plane of the station, base frame.
struct BoardPose {
  Vec2 xy_m = Vec2::Zero();  ///< where the board frame's origin is
  double yaw_rad = 0.0;
  Vec2 to_base(const Vec2& board_xy) const;
  Vec2 to_board(const Vec2& base_xy) const;
};

/// Friction and press forces.
struct DragModel {
  double cup_board_friction = 0.9;   ///< silicone lip on solder mask
  double belt_board_friction = 0.5;  ///< rubber belt under FR4
  double press_force_n = 2.0;        ///< the lip's push at the commanded height
  double absorber_stiffness_n_per_m = 1500.0;
};

/// The cup's push on the board now.
double press_force_n(const ChamberSeal& seal, const DragModel& drag);
/// The suction's pull, vacuum times the cup's area, summed over the chambers.
double suction_force_n(const std::array<double, 4>& vacuum_pa, const SmartCupModel& cup);

/// The board's pose after `dt_s` with the cup at `cup_xy_m` moving at
/// `cup_velocity` and the belt at `belt_velocity` (both base frame).
BoardPose drag_step(const BoardPose& pose, const PcbBoard& board, const ChamberSeal& seal,
                    const Vec2& cup_xy_m, const Vec2& cup_velocity, const Vec2& belt_velocity,
                    double dt_s, const DragModel& drag, const SmartCupModel& cup);

}  // namespace pickcell::sim::pcb

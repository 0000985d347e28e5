#include "pickcell/drivers/sim/pcb/belt_drag.hpp"

#include <gtest/gtest.h>

#include "flat_board.hpp"

namespace pickcell::sim::pcb {
namespace {

const Vec2 kBelt(0.0, 0.094);

ChamberSeal pressed(double vacuum_pa) {
  ChamberSeal s;
  s.touching = true;
  s.vacuum_pa = {vacuum_pa, vacuum_pa, vacuum_pa, vacuum_pa};
  return s;
}

BoardPose run(const PcbBoard& b, const ChamberSeal& seal, const Vec2& cup, const Vec2& cup_v,
              const DragModel& drag = {}) {
  BoardPose pose;
  Vec2 c = cup;
  for (int i = 0; i < 5; ++i) {
    pose = drag_step(pose, b, seal, c, cup_v, kBelt, 0.01, drag, SmartCupModel{});
    c += cup_v * 0.01;
  }
  return pose;
}

TEST(BeltDrag, AFreeBoardRidesTheBelt) {
  ChamberSeal off;  // not touching
  const BoardPose p = run(flat_board(), off, Vec2::Zero(), Vec2::Zero());
  EXPECT_NEAR(p.xy_m.y(), 0.094 * 0.05, 1e-12);
  EXPECT_DOUBLE_EQ(p.yaw_rad, 0.0);
}

// The paper's suspicion: a cup held still for the 50 ms read holds the board
// while the belt runs on, so the board falls behind the encoder by the belt's
// travel (4.7 mm), and turns when the cup is off its centroid.
TEST(BeltDrag, ACupHeldStillHoldsTheBoardAgainstTheBelt) {
  const PcbBoard b = flat_board();
  const BoardPose centred = run(b, pressed(5000), Vec2::Zero(), Vec2::Zero());
  EXPECT_NEAR(centred.xy_m.norm(), 0.0, 1e-9);
  EXPECT_NEAR(centred.yaw_rad, 0.0, 1e-9);
  const BoardPose off_centre = run(b, pressed(5000), Vec2(0.03, 0.0), Vec2::Zero());
  EXPECT_GT(std::abs(off_centre.yaw_rad), 0.01);
  // It turns about the cup: the point under the cup stays put.
  EXPECT_NEAR((off_centre.to_base(Vec2(0.03, 0.0)) - Vec2(0.03, 0.0)).norm(), 0.0, 1e-4);
}

TEST(BeltDrag, ACupFollowingTheBeltLeavesTheBoardOnIt) {
  const BoardPose p = run(flat_board(), pressed(5000), Vec2(0.03, 0.0), kBelt);
  EXPECT_NEAR(p.xy_m.y(), 0.094 * 0.05, 1e-12);
  EXPECT_DOUBLE_EQ(p.yaw_rad, 0.0);
}

TEST(BeltDrag, AWeakGripLetsTheBeltCarryTheBoardUnderTheCup) {
  DragModel slippery;
  slippery.cup_board_friction = 0.1;
  const BoardPose p = run(flat_board(), pressed(0.0), Vec2::Zero(), Vec2::Zero(), slippery);
  EXPECT_NEAR(p.xy_m.y(), 0.094 * 0.05, 1e-12);
}

}  // namespace
}  // namespace pickcell::sim::pcb

#include "pickcell/drivers/sim/pcb/chamber_seal.hpp"

#include <gtest/gtest.h>

#include "flat_board.hpp"
#include "pickcell/core/pcb/chamber_direction.hpp"

namespace pickcell::sim::pcb {
namespace {

using pickcell::pcb::haptic_direction_tool;
using pickcell::pcb::mean_vacuum_pa;

constexpr double kLip = 0.0011;  // the commanded lip height: 0.5 mm into a 1.6 mm board

TEST(ChamberSeal, AFlatBoardSealsEveryChamberAlike) {
  const PcbBoard b = flat_board();
  const SmartCupModel cup;
  const ChamberSeal s = seal_chambers(b, Vec2::Zero(), 0.0, kLip, cup);
  EXPECT_TRUE(s.touching);
  for (double p : s.vacuum_pa) {
    EXPECT_GT(p, 0.9 * cup.source_vacuum_pa);
    EXPECT_NEAR(p, s.vacuum_pa[0], 1.0);
  }
}

TEST(ChamberSeal, ACupInTheAirHoldsNoVacuum) {
  const SmartCupModel cup;
  for (double p : open_cup_vacuum(cup)) EXPECT_LT(p, 20.0);
  // Commanded well above the board: every chamber leaks.
  const ChamberSeal s = seal_chambers(flat_board(), Vec2::Zero(), 0.0, 0.006, cup);
  EXPECT_FALSE(s.touching);
  EXPECT_LT(mean_vacuum_pa(s.vacuum_pa), 200.0);
}

// A hole in chamber 2's quadrant (-x, -y) drains chamber 2 most, its
// neighbours 1 and 3 less, and the opposite chamber 4 least; eq. 1 then
// points away from the hole.
TEST(ChamberSeal, AHoleDrainsItsChamberAndLessItsNeighbours) {
  PcbBoard b = flat_board();
  b.vias.push_back({Vec2(-0.005, -0.005), 0.0004});
  const ChamberSeal s = seal_chambers(b, Vec2::Zero(), 0.0, kLip, SmartCupModel{});
  EXPECT_LT(s.vacuum_pa[1], s.vacuum_pa[0]);
  EXPECT_LT(s.vacuum_pa[1], s.vacuum_pa[2]);
  EXPECT_LT(s.vacuum_pa[0], s.vacuum_pa[3]);
  EXPECT_LT(s.vacuum_pa[2], s.vacuum_pa[3]);
  const Vec2 v = haptic_direction_tool(s.vacuum_pa, 10.0);
  EXPECT_GT(v.x(), 0.5);
  EXPECT_GT(v.y(), 0.5);
}

TEST(ChamberSeal, TheSameHoleInAnotherQuadrantFollowsTheCupsYaw) {
  PcbBoard b = flat_board();
  b.vias.push_back({Vec2(-0.005, -0.005), 0.0004});
  // Turned by 180 degrees, the hole lies under the tool's +x +y: chamber 4.
  const ChamberSeal s = seal_chambers(b, Vec2::Zero(), std::numbers::pi, kLip, SmartCupModel{});
  for (int i = 0; i < 3; ++i) EXPECT_LT(s.vacuum_pa[3], s.vacuum_pa[i]);
}

// The paper's Fig. 1 case: the cup half on a flat IC holds more vacuum on
// the IC's side, and eq. 1 points onto the IC.
TEST(ChamberSeal, ACupHalfOnAFlatIcReadsMoreOnTheIcSide) {
  PcbBoard b = flat_board();
  add_block(b, Vec2(0.0, -0.03), Vec2(0.04, 0.03), 0.0015);  // IC on +x of the cup centre
  const ChamberSeal s = seal_chambers(b, Vec2(0.001, 0.0), 0.0, kLip, SmartCupModel{});
  EXPECT_GT(s.vacuum_pa[0] + s.vacuum_pa[3], 2.0 * (s.vacuum_pa[1] + s.vacuum_pa[2]));
  const Vec2 v = haptic_direction_tool(s.vacuum_pa, 10.0);
  EXPECT_GT(v.x(), 0.9);
  EXPECT_GT(s.rise_m, 0.0);  // the IC pushed the cup up
  // Fully on the IC it seals.
  const ChamberSeal on = seal_chambers(b, Vec2(0.02, 0.0), 0.0, kLip, SmartCupModel{});
  EXPECT_GT(mean_vacuum_pa(on.vacuum_pa), 10000.0);
}

TEST(ChamberSeal, OverTheBoardEdgeTheOutsideChambersLeak) {
  const PcbBoard b = flat_board(0.1, 0.08);
  // Cup centre 5 mm inside the +y edge: chambers 3 and 4 hang over it.
  const ChamberSeal s = seal_chambers(b, Vec2(0.0, 0.035), 0.0, kLip, SmartCupModel{});
  EXPECT_LT(s.vacuum_pa[2] + s.vacuum_pa[3], s.vacuum_pa[0] + s.vacuum_pa[1]);
  EXPECT_LT(haptic_direction_tool(s.vacuum_pa, 10.0).y(), -0.9);
  // The orifices isolate the chambers: with half the lip over the table the
  // two on the board still hold some vacuum, the two over it next to none;
  // with most of the lip off the board there is no hold.
  const ChamberSeal on_edge = seal_chambers(b, Vec2(0.0, 0.04), 0.0, kLip, SmartCupModel{});
  EXPECT_LT(on_edge.vacuum_pa[2] + on_edge.vacuum_pa[3], 0.2 * on_edge.vacuum_pa[0]);
  const ChamberSeal off = seal_chambers(b, Vec2(0.0, 0.047), 0.0, kLip, SmartCupModel{});
  EXPECT_LT(mean_vacuum_pa(off.vacuum_pa), 2000.0);
}

TEST(ChamberSeal, MoreLeakMeansLessVacuum) {
  const SmartCupModel cup;
  const std::array<double, 4> wall{1e-9, 1e-9, 1e-9, 1e-9};
  const auto tight = solve_chambers({0, 0, 0, 0}, wall, cup);
  const auto leaky = solve_chambers({1e-8, 0, 0, 0}, wall, cup);
  const auto leakier = solve_chambers({1e-7, 0, 0, 0}, wall, cup);
  EXPECT_NEAR(tight[0], cup.source_vacuum_pa, 1.0);
  EXPECT_LT(leaky[0], tight[0]);
  EXPECT_LT(leakier[0], leaky[0]);
  EXPECT_LT(leakier[1], leaky[1]);  // through the wall, the neighbour loses too
}

}  // namespace
}  // namespace pickcell::sim::pcb

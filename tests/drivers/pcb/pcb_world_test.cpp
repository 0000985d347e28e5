#include "pickcell/drivers/sim/pcb/pcb_world.hpp"

#include <gtest/gtest.h>

#include "flat_board.hpp"
#include "pickcell/core/pcb/chamber_direction.hpp"
#include "pickcell/core/pcb/grasp_point.hpp"

namespace pickcell::sim::pcb {
namespace {

using pickcell::pcb::mean_vacuum_pa;

PcbSceneConfig table() {
  PcbSceneConfig s;
  s.camera_error_m = 0.0;
  return s;
}

TEST(PcbWorld, AFlatBoardIsPickedFromTheTable) {
  BoardPose pose;
  pose.xy_m = Vec2(0.5, 0.0);
  PcbWorld w(table(), flat_board(), pose, 1);
  const auto grasp = w.press(Vec2(0.5, 0.0), 0.0, 0.0011, 0.05, Vec2::Zero());
  EXPECT_GT(mean_vacuum_pa(grasp), 10000.0);
  EXPECT_NEAR(w.now_s(), 0.05, 1e-12);
  const auto lifted = w.lift(0.3);
  EXPECT_TRUE(w.board_lifted());
  EXPECT_GT(mean_vacuum_pa(lifted), 2000.0);
  EXPECT_TRUE(w.transport());
}

TEST(PcbWorld, ABoardThatDoesNotHoldStaysAndTheCupReadsTheNoise) {
  BoardPose pose;
  pose.xy_m = Vec2(0.5, 0.0);
  PcbWorld w(table(), flat_board(), pose, 1);
  w.press(Vec2(0.5, 0.039), 0.0, 0.0011, 0.05, Vec2::Zero());  // mostly over the edge
  const auto lifted = w.lift(0.3);
  EXPECT_FALSE(w.board_lifted());
  EXPECT_LT(mean_vacuum_pa(lifted), 100.0);
  EXPECT_FALSE(w.transport());
}

TEST(PcbWorld, TheEncoderCountsTheBeltsTravel) {
  PcbSceneConfig s = table();
  s.belt_velocity = Vec2(0.0, 0.094);
  PcbWorld w(s, flat_board(), BoardPose{}, 1);
  w.advance(1.0);
  const double per_pulse = std::numbers::pi * 0.05 / 2000;
  EXPECT_NEAR(w.encoder_count() * per_pulse, 0.094, per_pulse);
  EXPECT_NEAR(w.board_pose().xy_m.y(), 0.094, 1e-12);
}

// The camera image, segmented by core, gives the board's contour mean within
// a pixel or two of the truth when the calibration is exact.
TEST(PcbWorld, TheRenderedImageLocatesTheBoard) {
  BoardPose pose;
  pose.xy_m = Vec2(0.51, -0.02);
  pose.yaw_rad = 0.3;
  PcbWorld w(table(), flat_board(), pose, 1);
  PlaneCalibration cal;
  const cv::Mat img = w.render(cal);
  const auto uv =
      pickcell::pcb::contour_mean_px(pickcell::pcb::segment_board(img, cv::Scalar(70, 70, 70), 60));
  ASSERT_TRUE(uv.has_value());
  const Vec2 xy = pickcell::pcb::pixel_to_base(cal, *uv);
  EXPECT_NEAR((xy - pose.xy_m).norm(), 0.0, 0.0015);
}

// A tap hears the pause's samples that press() averages and samples through
// the lift, and changes nothing the world does or reads.
TEST(PcbWorld, AChamberTapListensWithoutChangingTheWorld) {
  BoardPose pose;
  pose.xy_m = Vec2(0.5, 0.0);
  PcbWorld plain(table(), flat_board(), pose, 4);
  PcbWorld tapped(table(), flat_board(), pose, 4);
  std::vector<std::pair<double, std::array<double, 4>>> heard;
  tapped.set_chamber_tap(
      [&](double t, const std::array<double, 4>& pa) { heard.emplace_back(t, pa); });
  for (PcbWorld* w : {&plain, &tapped}) w->press(Vec2(0.5, 0.01), 0.0, 0.0011, 0.05, Vec2::Zero());
  ASSERT_EQ(heard.size(), 5u);  // 50 ms at 100 Hz
  std::array<double, 4> mean{};
  for (const auto& [t, pa] : heard)
    for (int i = 0; i < 4; ++i) mean[i] += pa[i] / 5.0;
  const auto a = plain.lift(0.3);
  const auto b = tapped.lift(0.3);
  EXPECT_EQ(a, b);
  EXPECT_EQ(heard.size(), 5u + 30u);
  EXPECT_EQ(heard.back().second, b);  // the last sample is the reading
  EXPECT_DOUBLE_EQ(heard.back().first, tapped.now_s());
  EXPECT_EQ(plain.transport(), tapped.transport());
  EXPECT_TRUE(tapped.carry(0.5, 0.2));
  EXPECT_EQ(heard.size(), 35u + 50u);
  EXPECT_GT(mean_vacuum_pa(heard.back().second), 2000.0);
  tapped.release(0.2);
  EXPECT_FALSE(tapped.board_lifted());
}

// A second board lying on the first (issue 11 §2: FML). The first board,
// 100 x 80 mm, lies at (0.5, 0); the cup comes down on its left half.
struct Stack {
  PcbWorld world;
  double m1_kg, m2_kg;
};

Stack stacked(const Vec2& second_at_m, const PcbSceneConfig& scene = table()) {
  BoardPose pose;
  pose.xy_m = Vec2(0.5, 0.0);
  Stack s{PcbWorld(scene, flat_board(), pose, 1), 0.0, 0.0};
  RestingBoard second;
  second.board = flat_board(0.06, 0.05);
  second.on_first.xy_m = second_at_m;
  s.m1_kg = s.world.board().mass_kg;
  s.m2_kg = second.board.mass_kg;
  s.world.lay_second_board(std::move(second));
  return s;
}

TEST(PcbWorldStacked, ABoardRestingOnTheLiftedOneRidesAlongAndWeighsWithIt) {
  // Its centre over the first board's right half, clear of the cup.
  Stack s = stacked(Vec2(0.03, 0.0));
  s.world.press(Vec2(0.47, 0.0), 0.0, 0.0011, 0.05, Vec2::Zero());
  s.world.lift(0.3);
  EXPECT_EQ(s.world.boards_lifted(), 2);
  // Loose on the first board, it slides off at the arm's next move (8 m/s²
  // beats 0.35 g), and the cup holds the first board alone.
  EXPECT_FALSE(s.world.second_board().has_value());
  EXPECT_NEAR(s.world.hanging_mass_kg(), s.m1_kg, 1e-12);
  EXPECT_TRUE(s.world.transport());
}

TEST(PcbWorldStacked, TheLiftedPayloadIsBothBoardsAtTheTop) {
  Stack s = stacked(Vec2(0.03, 0.0));
  s.world.press(Vec2(0.47, 0.0), 0.0, 0.0011, 0.05, Vec2::Zero());
  double at_top_kg = 0.0;
  s.world.set_chamber_tap(
      [&](double, const std::array<double, 4>&) { at_top_kg = s.world.hanging_mass_kg(); });
  s.world.lift(0.3);
  EXPECT_NEAR(at_top_kg, s.m1_kg + s.m2_kg, 1e-12);
}

TEST(PcbWorldStacked, ABoardOverTheEdgeSlidesOffAndOnlyTheFirstComesUp) {
  // Its centre 6 mm beyond the first board's right edge: it tips off as the
  // first board rises.
  Stack s = stacked(Vec2(0.056, 0.0));
  s.world.press(Vec2(0.47, 0.0), 0.0, 0.0011, 0.05, Vec2::Zero());
  double at_top_kg = 0.0;
  s.world.set_chamber_tap(
      [&](double, const std::array<double, 4>&) { at_top_kg = s.world.hanging_mass_kg(); });
  s.world.lift(0.3);
  EXPECT_EQ(s.world.boards_lifted(), 1);
  EXPECT_NEAR(at_top_kg, s.m1_kg, 1e-12);
  EXPECT_TRUE(s.world.second_board().has_value());  // still lying there
}

TEST(PcbWorldStacked, ALipWhollyOnTheSecondBoardLiftsItAlone) {
  Stack s = stacked(Vec2(0.02, 0.0));
  const auto grasp = s.world.press(Vec2(0.52, 0.0), 0.0, 0.0011, 0.05, Vec2::Zero());
  EXPECT_GT(mean_vacuum_pa(grasp), 2000.0);  // the cup feels the top board
  double at_top_kg = 0.0;
  s.world.set_chamber_tap(
      [&](double, const std::array<double, 4>&) { at_top_kg = s.world.hanging_mass_kg(); });
  s.world.lift(0.3);
  EXPECT_EQ(s.world.boards_lifted(), 1);
  EXPECT_NEAR(at_top_kg, s.m2_kg, 1e-12);
}

// Where the cup's lip crosses the second board's edge it spans a 1.6 mm step:
// the seal leaks there, as over a component edge.
TEST(PcbWorldStacked, TheCupFeelsTheStepAtTheSecondBoardsEdge) {
  Stack clear = stacked(Vec2(0.03, 0.0));
  Stack across = stacked(Vec2(0.03, 0.0));
  const auto sealed = clear.world.press(Vec2(0.47, 0.0), 0.0, 0.0011, 0.05, Vec2::Zero());
  const auto leaking = across.world.press(Vec2(0.50, 0.0), 0.0, 0.0011, 0.05, Vec2::Zero());
  EXPECT_LT(mean_vacuum_pa(leaking), 0.5 * mean_vacuum_pa(sealed));
}

// The camera sees the second board on top, its edge apart from the first.
TEST(PcbWorldStacked, TheSegmentationTellsTheTwoBoardsApart) {
  Stack s = stacked(Vec2(0.03, 0.0));
  PlaneCalibration cal;
  const cv::Mat img = s.world.render(cal);
  const cv::Mat mask = pickcell::pcb::segment_board(img, cv::Scalar(70, 70, 70), 60.0);
  // The largest blob is the first board's visible part: its area, not both's.
  const double area = pickcell::pcb::board_area_m2(mask, cal);
  const double visible = 0.1 * 0.08 - 0.05 * 0.05;  // the second covers 50 x 50 mm of it
  EXPECT_NEAR(area, visible, 0.06 * visible);
}

}  // namespace
}  // namespace pickcell::sim::pcb

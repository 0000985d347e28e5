#include "pickcell/drivers/sim/pcb/pcb_board.hpp"

#include <gtest/gtest.h>

#include <opencv2/core.hpp>

namespace pickcell::sim::pcb {
namespace {

double tallest_part_m(const PcbBoard& b) {
  double h = 0.0;
  for (const BoardPart& p : b.parts) h = std::max(h, p.height_m);
  return h;
}

TEST(PcbBoard, TheSameSeedGivesTheSameBoard) {
  for (BoardLevel level : {BoardLevel::kBaseplate, BoardLevel::kRaw}) {
    const PcbBoard a = generate_board(level, 42), b = generate_board(level, 42);
    EXPECT_EQ(cv::norm(a.height_m, b.height_m, cv::NORM_INF), 0.0);
    EXPECT_EQ(a.vias.size(), b.vias.size());
    const PcbBoard c = generate_board(level, 43);
    EXPECT_TRUE(c.height_m.size() != a.height_m.size() ||
                cv::norm(a.height_m, c.height_m, cv::NORM_INF) > 0.0);
  }
}

TEST(PcbBoard, BaseplatesAreBareButHoledAndRawBoardsCarryTallParts) {
  int raw_with_tall = 0, raw_with_flat_ic = 0;
  for (std::uint64_t seed = 0; seed < 20; ++seed) {
    const PcbBoard l1 = generate_board(BoardLevel::kBaseplate, seed);
    EXPECT_TRUE(l1.parts.empty());
    EXPECT_FALSE(l1.vias.empty());
    const PcbBoard l2 = generate_board(BoardLevel::kRaw, seed);
    if (tallest_part_m(l2) > 0.005) ++raw_with_tall;
    for (const BoardPart& p : l2.parts)
      if (p.flat_top && std::min(p.size_m.x(), p.size_m.y()) > 0.014) {
        ++raw_with_flat_ic;
        break;
      }
  }
  EXPECT_GE(raw_with_tall, 10);
  EXPECT_GE(raw_with_flat_ic, 15);
}

TEST(PcbBoard, HeightIsZeroOffTheBoardAndTheViaMapMatchesTheList) {
  const PcbBoard b = generate_board(BoardLevel::kBaseplate, 7);
  EXPECT_EQ(b.height_at(Vec2(1.0, 1.0)), 0.0);
  const Vec2 corner = b.raster_origin_m;  // inside the margin, off the board
  EXPECT_EQ(b.height_at(corner), 0.0);
  // Every listed hole is open in the map.
  for (const Via& v : b.vias) {
    const int c = static_cast<int>(std::lround((v.xy_m.x() - b.raster_origin_m.x()) / b.cell_m));
    const int r = static_cast<int>(std::lround((v.xy_m.y() - b.raster_origin_m.y()) / b.cell_m));
    EXPECT_EQ(b.via_map.at<std::uint8_t>(r, c), 255);
  }
  EXPECT_GT(b.mass_kg, 0.005);
  EXPECT_LT(b.mass_kg, 0.2);
}

TEST(PcbBoard, WarpedBaseplatesRestOnTheirLowestPoint) {
  for (std::uint64_t seed = 0; seed < 10; ++seed) {
    const PcbBoard b = generate_board(BoardLevel::kBaseplate, seed);
    double lowest = 1.0;
    for (int r = 0; r < b.height_m.rows; ++r)
      for (int c = 0; c < b.height_m.cols; ++c) {
        const float h = b.height_m.at<float>(r, c);
        if (h > 0.0f) lowest = std::min(lowest, static_cast<double>(h));
      }
    EXPECT_NEAR(lowest, b.thickness_m, 0.0003) << seed;
  }
}

}  // namespace
}  // namespace pickcell::sim::pcb

#pragma once
// Seeded waste PCBs as a height map plus a via map (PCB paper, section III.B):
//  - Level 1: dismantled baseplates, little on them, but warped (a bow and
//    sometimes a crease from the dismantling machine), with the open holes of
//    pulled components, scattered vias and residual solder.
//  - Level 2: raw boards with ICs (flat tops, rows of leads round them),
//    connectors, electrolytic capacitors, pin headers and small SMD parts of
//    varied heights and footprints, and dense vias.

#include <cstdint>
#include <opencv2/core/mat.hpp>
#include <vector>

#include "pickcell/core/geometry.hpp"

namespace pickcell::sim::pcb {

enum class BoardLevel { kBaseplate = 1, kRaw = 2 };

/// A hole through the board (a via, an emptied pin hole, a mounting hole).
struct Via {
  Vec2 xy_m = Vec2::Zero();  ///< board frame
  double radius_m = 0.0;
};

/// A part standing on the board, for tests and the console's top view.
struct BoardPart {
  Vec2 centre_m = Vec2::Zero();  ///< board frame
  Vec2 size_m = Vec2::Zero();    ///< footprint along board x and y
  double height_m = 0.0;         ///< above the board surface
  bool flat_top = false;         ///< a top the lip can seal on (an IC)
};

/// One board. Board frame: origin at the centre of its bounding box, x along
/// its width, z up from the station surface it lies on.
struct PcbBoard {
  BoardLevel level = BoardLevel::kBaseplate;
  Polygon2 outline_m;  ///< board frame
  double thickness_m = 0.0016;
  double mass_kg = 0.0;
  double cell_m = 0.00025;              ///< raster pitch
  Vec2 raster_origin_m = Vec2::Zero();  ///< board-frame centre of pixel (0, 0)
  cv::Mat height_m;       ///< CV_32F: surface height above the station; 0 off the board
  cv::Mat via_map;        ///< CV_8U: 255 where a hole goes through
  std::vector<Via> vias;  ///< the same holes as a list (what the seal model sums)
  std::vector<BoardPart> parts;

  /// The surface height at a board-frame point (0 off the raster).
  double height_at(const Vec2& xy_m) const {
    const int c = static_cast<int>((xy_m.x() - raster_origin_m.x()) / cell_m + 0.5);
    const int r = static_cast<int>((xy_m.y() - raster_origin_m.y()) / cell_m + 0.5);
    if (c < 0 || r < 0 || c >= height_m.cols || r >= height_m.rows) return 0.0;
    return height_m.at<float>(r, c);
  }
  /// The centroid of the outline (where the belt's drag acts).
  Vec2 centroid_m() const;
};

/// The knobs of the generator; the defaults are the calibrated ones.
struct BoardGenConfig {
  double cell_m = 0.00025;
  // Level 1
  double l1_via_density_per_m2 = 6000.0;     ///< scattered small vias
  int l1_pin_rows_max = 3;                   ///< rows of emptied through-holes
  double l1_open_pin_fraction = 0.5;         ///< pin holes left open (the rest hold solder)
  double l1_solder_density_per_m2 = 1500.0;  ///< residual solder bumps
  double l1_crease_probability = 0.35;
  double l1_max_crease_rad = 0.12;
  double l1_max_bow_m = 0.004;
  // Level 2
  double l2_via_density_per_m2 = 12000.0;
  double l2_smd_density_per_m2 = 7000.0;
};

/// A board drawn from the seed: same seed, same board.
PcbBoard generate_board(BoardLevel level, std::uint64_t seed, const BoardGenConfig& config = {});

}  // namespace pickcell::sim::pcb

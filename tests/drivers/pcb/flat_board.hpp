#pragma once
// Hand-made boards for the seal and drag tests: a flat 1.6 mm board on the
// station, optionally with a flat block (an IC) and holes.

#include <opencv2/core.hpp>

#include "pickcell/drivers/sim/pcb/pcb_board.hpp"

namespace pickcell::sim::pcb {

inline PcbBoard flat_board(double width_m = 0.1, double height_m = 0.08) {
  PcbBoard b;
  b.cell_m = 0.00025;
  b.outline_m = {{-0.5 * width_m, -0.5 * height_m},
                 {0.5 * width_m, -0.5 * height_m},
                 {0.5 * width_m, 0.5 * height_m},
                 {-0.5 * width_m, 0.5 * height_m}};
  const double margin = 0.002;
  b.raster_origin_m = Vec2(-0.5 * width_m - margin, -0.5 * height_m - margin);
  const int cols = static_cast<int>((width_m + 2 * margin) / b.cell_m) + 1;
  const int rows = static_cast<int>((height_m + 2 * margin) / b.cell_m) + 1;
  b.height_m = cv::Mat::zeros(rows, cols, CV_32F);
  const int m = static_cast<int>(margin / b.cell_m);
  b.height_m(cv::Rect(m, m, cols - 2 * m, rows - 2 * m)).setTo(b.thickness_m);
  b.via_map = cv::Mat::zeros(rows, cols, CV_8U);
  b.mass_kg = width_m * height_m * b.thickness_m * 1850.0;
  return b;
}

/// Raises the board-frame box [lo, hi] by `h_m` above the board surface.
inline void add_block(PcbBoard& b, const Vec2& lo, const Vec2& hi, double h_m) {
  const int c0 = static_cast<int>((lo.x() - b.raster_origin_m.x()) / b.cell_m);
  const int r0 = static_cast<int>((lo.y() - b.raster_origin_m.y()) / b.cell_m);
  const int c1 = static_cast<int>((hi.x() - b.raster_origin_m.x()) / b.cell_m);
  const int r1 = static_cast<int>((hi.y() - b.raster_origin_m.y()) / b.cell_m);
  b.height_m(cv::Rect(c0, r0, c1 - c0, r1 - r0)).setTo(b.thickness_m + h_m);
}

}  // namespace pickcell::sim::pcb

#include "pickcell/drivers/sim/pcb/pcb_board.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <random>

namespace pickcell::sim::pcb {

namespace {

constexpr double kFr4DensityKgPerM3 = 1850.0;
// Parts are mostly plastic and air: an effective density over their bounding box.
constexpr double kPartDensityKgPerM3 = 600.0;

class Draw {
 public:
  explicit Draw(std::uint64_t seed) : rng_(seed) {}
  double uniform(double lo, double hi) {
    return std::uniform_real_distribution<double>(lo, hi)(rng_);
  }
  int integer(int lo, int hi) { return std::uniform_int_distribution<int>(lo, hi)(rng_); }
  bool chance(double p) { return uniform(0.0, 1.0) < p; }
  int poisson(double mean) { return mean <= 0.0 ? 0 : std::poisson_distribution<int>(mean)(rng_); }

 private:
  std::mt19937_64 rng_;
};

/// The board being built: rasters in pixels, parts in metres.
class Builder {
 public:
  Builder(PcbBoard& board, double width_m, double height_m) : b_(board) {
    const double margin = 0.002;
    b_.raster_origin_m = Vec2(-0.5 * width_m - margin, -0.5 * height_m - margin);
    const int cols = static_cast<int>(std::ceil((width_m + 2 * margin) / b_.cell_m)) + 1;
    const int rows = static_cast<int>(std::ceil((height_m + 2 * margin) / b_.cell_m)) + 1;
    mask_ = cv::Mat::zeros(rows, cols, CV_8U);
    parts_ = cv::Mat::zeros(rows, cols, CV_32F);
    occupied_ = cv::Mat::zeros(rows, cols, CV_8U);
    b_.via_map = cv::Mat::zeros(rows, cols, CV_8U);
  }

  cv::Point px(const Vec2& xy) const {
    return {static_cast<int>(std::lround((xy.x() - b_.raster_origin_m.x()) / b_.cell_m)),
            static_cast<int>(std::lround((xy.y() - b_.raster_origin_m.y()) / b_.cell_m))};
  }
  Vec2 at(int col, int row) const {
    return b_.raster_origin_m + Vec2(col * b_.cell_m, row * b_.cell_m);
  }
  cv::Rect rect(const Vec2& centre, const Vec2& size) const {
    const cv::Point lo = px(centre - 0.5 * size);
    const cv::Point hi = px(centre + 0.5 * size);
    return cv::Rect(lo, hi) & cv::Rect(0, 0, mask_.cols, mask_.rows);
  }

  void fill_outline() {
    std::vector<cv::Point> pts;
    for (const Vec2& v : b_.outline_m) pts.push_back(px(v));
    cv::fillPoly(mask_, std::vector<std::vector<cv::Point>>{pts}, 255);
    // Keep parts and holes clear of the edge.
    cv::erode(mask_, inner_, cv::getStructuringElement(cv::MORPH_RECT, cv::Size(9, 9)));
  }

  /// Whether a footprint (with `clearance_m` round it) is on the board and free.
  bool free(const Vec2& centre, const Vec2& size, double clearance_m) const {
    const cv::Rect r = rect(centre, size + Vec2::Constant(2 * clearance_m));
    const cv::Rect want = rect(centre, size);
    if (r.area() == 0 || want.area() == 0) return false;
    if (cv::countNonZero(inner_(want)) != want.area()) return false;
    return cv::countNonZero(occupied_(r)) == 0;
  }
  void occupy(const Vec2& centre, const Vec2& size) { occupied_(rect(centre, size)).setTo(255); }

  /// A block of height `h` (above the board), at least what is there.
  void block(const Vec2& centre, const Vec2& size, double h) {
    cv::Mat roi = parts_(rect(centre, size));
    cv::max(roi, h, roi);
  }
  void disc(const Vec2& centre, double radius, double h) {
    const cv::Rect r = rect(centre, Vec2::Constant(2 * radius));
    for (int row = r.y; row < r.y + r.height; ++row)
      for (int col = r.x; col < r.x + r.width; ++col)
        if ((at(col, row) - centre).norm() <= radius) {
          float& v = parts_.at<float>(row, col);
          v = std::max(v, static_cast<float>(h));
        }
  }
  /// A solder dome: h (1 - (d/r)^2).
  void dome(const Vec2& centre, double radius, double h) {
    const cv::Rect r = rect(centre, Vec2::Constant(2 * radius));
    for (int row = r.y; row < r.y + r.height; ++row)
      for (int col = r.x; col < r.x + r.width; ++col) {
        const double d = (at(col, row) - centre).norm() / radius;
        if (d >= 1.0) continue;
        float& v = parts_.at<float>(row, col);
        v = std::max(v, static_cast<float>(h * (1.0 - d * d)));
      }
  }
  void hole(const Vec2& centre, double radius) {
    if (inner_.at<std::uint8_t>(std::clamp(px(centre).y, 0, inner_.rows - 1),
                                std::clamp(px(centre).x, 0, inner_.cols - 1)) == 0)
      return;
    b_.vias.push_back({centre, radius});
    cv::circle(b_.via_map, px(centre), std::max(1, static_cast<int>(radius / b_.cell_m)), 255,
               cv::FILLED);
  }
  bool bare(const Vec2& xy) const {
    const cv::Point p = px(xy);
    if (p.x < 0 || p.y < 0 || p.x >= parts_.cols || p.y >= parts_.rows) return false;
    return inner_.at<std::uint8_t>(p) != 0 && parts_.at<float>(p) <= 0.0f;
  }
  void part(const Vec2& centre, const Vec2& size, double h, bool flat) {
    b_.parts.push_back({centre, size, h, flat});
    part_mass_kg_ += size.x() * size.y() * h * kPartDensityKgPerM3;
  }

  /// Heights = board surface (thickness + warp) + parts, on the board only.
  template <class Warp>
  void finish(const Warp& warp) {
    b_.height_m = cv::Mat::zeros(mask_.size(), CV_32F);
    double lowest = 1e9;
    // The board rests on its lowest point (a coarse grid finds it closely enough).
    for (int row = 0; row < mask_.rows; row += 8)
      for (int col = 0; col < mask_.cols; col += 8)
        if (mask_.at<std::uint8_t>(row, col)) lowest = std::min(lowest, warp(at(col, row)));
    for (int row = 0; row < mask_.rows; ++row) {
      const std::uint8_t* m = mask_.ptr<std::uint8_t>(row);
      const float* p = parts_.ptr<float>(row);
      float* h = b_.height_m.ptr<float>(row);
      for (int col = 0; col < mask_.cols; ++col)
        if (m[col])
          h[col] = static_cast<float>(b_.thickness_m + warp(at(col, row)) - lowest + p[col]);
    }
    const double area = std::abs(signed_area(b_.outline_m));
    b_.mass_kg = area * b_.thickness_m * kFr4DensityKgPerM3 + part_mass_kg_;
  }

 private:
  PcbBoard& b_;
  cv::Mat mask_, inner_, parts_, occupied_;
  double part_mass_kg_ = 0.0;
};

Polygon2 draw_outline(Draw& d, double w, double h) {
  const double x = 0.5 * w, y = 0.5 * h;
  if (!d.chance(0.4)) return {{-x, -y}, {x, -y}, {x, y}, {-x, y}};
  // An L-shape: one corner cut away (boards are rarely only rectangles).
  const double cx = d.uniform(0.15, 0.4) * w, cy = d.uniform(0.15, 0.4) * h;
  return {{-x, -y}, {x, -y}, {x, y - cy}, {x - cx, y - cy}, {x - cx, y}, {-x, y}};
}

void mounting_holes(Draw& d, Builder& b, double w, double h) {
  const int n = d.integer(0, 4);
  for (int i = 0; i < n; ++i) {
    const double sx = (i % 2) ? 1 : -1, sy = (i / 2) ? 1 : -1;
    b.hole(Vec2(sx * (0.5 * w - 0.005), sy * (0.5 * h - 0.005)), d.uniform(0.0015, 0.002));
  }
}

void scatter_vias(Draw& d, Builder& b, double w, double h, double density, bool on_bare_only) {
  const int n = d.poisson(density * w * h);
  for (int i = 0; i < n; ++i) {
    const Vec2 p(d.uniform(-0.5 * w, 0.5 * w), d.uniform(-0.5 * h, 0.5 * h));
    if (on_bare_only && !b.bare(p)) continue;
    b.hole(p, d.uniform(0.00015, 0.0003));
  }
}

void baseplate(Draw& d, Builder& b, double w, double h, const BoardGenConfig& c) {
  // Rows of emptied through-holes where parts were pulled off: some open,
  // some still plugged with a solder bump.
  const int rows = d.integer(0, c.l1_pin_rows_max);
  for (int r = 0; r < rows; ++r) {
    const int pins = d.integer(4, 20);
    const double pitch = 0.00254;
    const bool along_x = d.chance(0.5);
    const Vec2 dir = along_x ? Vec2(1, 0) : Vec2(0, 1);
    const double len = pins * pitch;
    const Vec2 start(d.uniform(-0.5 * w, 0.5 * w - (along_x ? len : 0.0)),
                     d.uniform(-0.5 * h, 0.5 * h - (along_x ? 0.0 : len)));
    const int lines = d.chance(0.5) ? 2 : 1;  // DIP parts leave two rows
    const Vec2 across = Vec2(-dir.y(), dir.x()) * 0.00762;
    for (int l = 0; l < lines; ++l)
      for (int i = 0; i < pins; ++i) {
        const Vec2 p = start + dir * (i * pitch) + across * l;
        if (d.chance(c.l1_open_pin_fraction))
          b.hole(p, d.uniform(0.0004, 0.0005));
        else
          b.dome(p, d.uniform(0.0008, 0.0011), d.uniform(0.0003, 0.0008));
      }
  }
  scatter_vias(d, b, w, h, c.l1_via_density_per_m2, false);
  const int bumps = d.poisson(c.l1_solder_density_per_m2 * w * h);
  for (int i = 0; i < bumps; ++i)
    b.dome(Vec2(d.uniform(-0.5 * w, 0.5 * w), d.uniform(-0.5 * h, 0.5 * h)),
           d.uniform(0.0005, 0.0015), d.uniform(0.0001, 0.0006));
}

void raw_board(Draw& d, Builder& b, double w, double h, const BoardGenConfig& c) {
  auto place = [&](Vec2 size, double clearance, auto&& draw_part) {
    for (int tries = 0; tries < 30; ++tries) {
      if (d.chance(0.5)) std::swap(size.x(), size.y());
      const Vec2 centre(d.uniform(-0.5 * w, 0.5 * w), d.uniform(-0.5 * h, 0.5 * h));
      if (!b.free(centre, size, clearance)) continue;
      b.occupy(centre, size + Vec2::Constant(2 * clearance));
      draw_part(centre, size);
      return;
    }
  };
  // ICs and shield cans: a flat top, and rows of gull-wing leads on two or
  // four sides.
  const int ics = d.integer(2, 5);
  for (int i = 0; i < ics; ++i) {
    const double sx = d.uniform(0.014, 0.04);
    const double sy = d.chance(0.6) ? sx : d.uniform(0.012, 0.04);
    const double hh = d.uniform(0.0009, 0.0025);
    const bool four_sides = d.chance(0.6);
    place(Vec2(sx + 0.002, sy + 0.002), 0.001, [&](Vec2 centre, Vec2 size) {
      const Vec2 body = size - Vec2::Constant(0.002);
      b.block(centre, body, hh);
      b.part(centre, body, hh, true);
      const double pitch = 0.00065, lead_h = 0.0004;
      for (int side = 0; side < 4; ++side) {
        if (!four_sides && side >= 2) break;
        const bool vertical = side < 2;  // leads on the left/right sides first
        const double sgn = (side % 2) ? 1.0 : -1.0;
        const double span = vertical ? body.y() : body.x();
        for (double t = -0.5 * span + pitch; t < 0.5 * span - 0.5 * pitch; t += pitch) {
          const Vec2 at = vertical ? centre + Vec2(sgn * (0.5 * body.x() + 0.0005), t)
                                   : centre + Vec2(t, sgn * (0.5 * body.y() + 0.0005));
          b.block(at, vertical ? Vec2(0.001, 0.0003) : Vec2(0.0003, 0.001), lead_h);
        }
      }
    });
  }
  // Connectors: tall shrouds, wider than a pin header, narrower than the cup.
  const int connectors = d.integer(0, 2);
  for (int i = 0; i < connectors; ++i) {
    const Vec2 size(d.uniform(0.01, 0.045), d.uniform(0.006, 0.014));
    const double hh = d.uniform(0.005, 0.013);
    place(size, 0.001, [&](Vec2 centre, Vec2 s) {
      b.block(centre, s, hh);
      b.part(centre, s, hh, false);
    });
  }
  // Electrolytic capacitors: cylinders narrower than the cup.
  const int caps = d.integer(0, 4);
  for (int i = 0; i < caps; ++i) {
    const double r = d.uniform(0.0025, 0.006);
    const double hh = d.uniform(0.005, 0.012);
    place(Vec2::Constant(2 * r), 0.001, [&](Vec2 centre, Vec2 s) {
      b.disc(centre, r, hh);
      b.part(centre, s, hh, false);
    });
  }
  // Pin headers: a plastic strip with tall square pins.
  const int headers = d.integer(0, 2);
  for (int i = 0; i < headers; ++i) {
    const int pins = d.integer(3, 20);
    const int lines = d.integer(1, 2);
    const Vec2 size(pins * 0.00254, lines * 0.00254);
    place(size, 0.001, [&](Vec2 centre, Vec2 s) {
      b.block(centre, s, 0.0025);
      const bool long_x = s.x() > s.y();
      for (int l = 0; l < lines; ++l)
        for (int p = 0; p < pins; ++p) {
          const double along = (p - 0.5 * (pins - 1)) * 0.00254;
          const double off = (l - 0.5 * (lines - 1)) * 0.00254;
          b.block(centre + (long_x ? Vec2(along, off) : Vec2(off, along)), Vec2::Constant(0.00064),
                  0.0085);
        }
      b.part(centre, s, 0.0085, false);
    });
  }
  // Small SMD parts: resistors, capacitors, diodes.
  const int smd = d.poisson(c.l2_smd_density_per_m2 * w * h);
  for (int i = 0; i < smd; ++i) {
    const Vec2 size(d.uniform(0.001, 0.0032), d.uniform(0.0005, 0.0016));
    const double hh = d.uniform(0.00035, 0.0011);
    place(size, 0.0003, [&](Vec2 centre, Vec2 s) {
      b.block(centre, s, hh);
      b.part(centre, s, hh, false);
    });
  }
  scatter_vias(d, b, w, h, c.l2_via_density_per_m2, true);
  const int bumps = d.poisson(0.5 * c.l1_solder_density_per_m2 * w * h);
  for (int i = 0; i < bumps; ++i) {
    const Vec2 p(d.uniform(-0.5 * w, 0.5 * w), d.uniform(-0.5 * h, 0.5 * h));
    if (b.bare(p)) b.dome(p, d.uniform(0.0005, 0.001), d.uniform(0.0001, 0.0004));
  }
}

}  // namespace

Vec2 PcbBoard::centroid_m() const {
  double a = 0.0;
  Vec2 c = Vec2::Zero();
  for (std::size_t i = 0; i < outline_m.size(); ++i) {
    const Vec2& p = outline_m[i];
    const Vec2& q = outline_m[(i + 1) % outline_m.size()];
    const double cross = p.x() * q.y() - q.x() * p.y();
    a += cross;
    c += (p + q) * cross;
  }
  return std::abs(a) > 1e-12 ? Vec2(c / (3.0 * a)) : Vec2::Zero();
}

PcbBoard generate_board(BoardLevel level, std::uint64_t seed, const BoardGenConfig& config) {
  Draw d(seed * 0x9E3779B97F4A7C15ull + static_cast<std::uint64_t>(level));
  PcbBoard board;
  board.level = level;
  board.cell_m = config.cell_m;
  const bool raw = level == BoardLevel::kRaw;
  const double w = raw ? d.uniform(0.08, 0.2) : d.uniform(0.07, 0.17);
  const double h = raw ? d.uniform(0.06, 0.15) : d.uniform(0.05, 0.13);
  board.outline_m = draw_outline(d, w, h);
  Builder b(board, w, h);
  b.fill_outline();
  mounting_holes(d, b, w, h);

  // Warp (dismantled baseplates mostly): a bow, and sometimes a crease.
  const double bow = raw ? d.uniform(0.0, 0.001) : d.uniform(0.0, config.l1_max_bow_m);
  const double bx = d.uniform(-1, 1), by = d.uniform(-1, 1), bxy = d.uniform(-0.5, 0.5);
  const bool crease = !raw && d.chance(config.l1_crease_probability);
  const double crease_slope = crease ? std::tan(d.uniform(0.02, config.l1_max_crease_rad)) : 0.0;
  const double ca = d.uniform(0.0, 2.0 * std::numbers::pi);
  const Vec2 crease_n(std::cos(ca), std::sin(ca));
  const Vec2 crease_at(d.uniform(-0.3 * w, 0.3 * w), d.uniform(-0.3 * h, 0.3 * h));
  auto warp = [&](const Vec2& p) {
    const double u = 2 * p.x() / w, v = 2 * p.y() / h;
    const double z = bow * (bx * u * u + by * v * v + bxy * u * v);
    return z + crease_slope * std::max(0.0, crease_n.dot(p - crease_at));
  };

  if (raw)
    raw_board(d, b, w, h, config);
  else
    baseplate(d, b, w, h, config);
  b.finish(warp);
  return board;
}

}  // namespace pickcell::sim::pcb

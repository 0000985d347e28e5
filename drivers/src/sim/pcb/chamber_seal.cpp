#include "pickcell/drivers/sim/pcb/chamber_seal.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <numbers>

namespace pickcell::sim::pcb {

namespace {

constexpr double kTwoPi = 2.0 * std::numbers::pi;

struct Ring {
  std::array<double, kLipSamples> c{}, s{};
  std::array<int, kLipSamples> chamber{};
  Ring() {
    for (int i = 0; i < kLipSamples; ++i) {
      const double a = kTwoPi * (i + 0.5) / kLipSamples;
      c[i] = std::cos(a);
      s[i] = std::sin(a);
      // Fig. 3b: chamber 4 on +x+y, 3 on -x+y, 2 on -x-y, 1 on +x-y.
      const int q = static_cast<int>(a / (0.5 * std::numbers::pi));
      chamber[i] = q == 0 ? 3 : q == 1 ? 2 : q == 2 ? 1 : 0;
    }
  }
};

const Ring& ring() {
  static const Ring r;
  return r;
}

/// A slit under `width_m` of lip: laminar (gap cubed) while narrow, an
/// orifice (gap, at the reference pressure drop) once wide; in series, so the
/// narrower law wins.
double gap_conductance(double gap_m, double width_m, const SmartCupModel& cup) {
  if (gap_m <= 0.0) return 0.0;
  const double slit =
      width_m * gap_m * gap_m * gap_m / (12.0 * cup.air_viscosity_pa_s * cup.lip_band_m);
  const double orifice = cup.discharge_coefficient * width_m * gap_m *
                         std::sqrt(2.0 / (cup.air_density_kg_per_m3 * cup.reference_drop_pa));
  return slit * orifice / (slit + orifice);
}

int chamber_of(double x, double y) {
  if (x >= 0) return y >= 0 ? 3 : 0;
  return y >= 0 ? 2 : 1;
}

}  // namespace

std::array<double, 4> solve_chambers(const std::array<double, 4>& leak,
                                     const std::array<double, 4>& wall, const SmartCupModel& cup) {
  // Unknowns: chamber vacuum P1..P4 and the manifold's Pm, in units of the
  // orifice conductance to keep the system well scaled. wall[k] couples
  // chamber k and k+1 (mod 4): 1-2, 2-3, 3-4, 4-1.
  const double g = cup.chamber_orifice_conductance;
  Eigen::Matrix<double, 5, 5> a = Eigen::Matrix<double, 5, 5>::Zero();
  Eigen::Matrix<double, 5, 1> b = Eigen::Matrix<double, 5, 1>::Zero();
  const double gl = cup.line_conductance / g;
  a(4, 4) = gl + 4.0;
  b(4) = gl * cup.source_vacuum_pa;
  for (int i = 0; i < 4; ++i) {
    a(4, i) = -1.0;
    a(i, 4) = -1.0;
    a(i, i) = 1.0 + leak[i] / g;
  }
  for (int k = 0; k < 4; ++k) {
    const int j = (k + 1) % 4;
    const double w = wall[k] / g;
    a(k, k) += w;
    a(j, j) += w;
    a(k, j) -= w;
    a(j, k) -= w;
  }
  const Eigen::Matrix<double, 5, 1> p = a.partialPivLu().solve(b);
  return {std::max(0.0, p(0)), std::max(0.0, p(1)), std::max(0.0, p(2)), std::max(0.0, p(3))};
}

std::array<double, 4> open_cup_vacuum(const SmartCupModel& cup) {
  const double ds = kTwoPi * cup.lip_radius_m / kLipSamples;
  // Lifted off: the whole mouth is open, a gap of half the radius all round.
  const double per_chamber = gap_conductance(0.5 * cup.lip_radius_m, ds, cup) * kLipSamples / 4.0;
  const std::array<double, 4> leak{per_chamber, per_chamber, per_chamber, per_chamber};
  const double w = cup.wall_base_conductance * 100.0;
  return solve_chambers(leak, {w, w, w, w}, cup);
}

ChamberSeal seal_chambers(const PcbBoard& board, const Vec2& cup_xy_m, double cup_yaw_rad,
                          double lip_height_m, const SmartCupModel& cup, double max_tilt_rad) {
  const Ring& rg = ring();
  const double cy = std::cos(cup_yaw_rad), sy = std::sin(cup_yaw_rad);
  auto to_board = [&](double x, double y) {
    return Vec2(cup_xy_m.x() + cy * x - sy * y, cup_xy_m.y() + sy * x + cy * y);
  };
  const double r = cup.lip_radius_m;

  // The surface under the lip, and its mean plane (least squares over the
  // ring), limited to the tilt the absorber allows.
  std::array<double, kLipSamples> h{};
  double gx = 0.0, gy = 0.0, top = 0.0;
  for (int i = 0; i < kLipSamples; ++i) {
    h[i] = board.height_at(to_board(r * rg.c[i], r * rg.s[i]));
    gx += h[i] * rg.c[i];
    gy += h[i] * rg.s[i];
    top = std::max(top, h[i]);
  }
  Vec2 slope(2.0 * gx / (kLipSamples * r), 2.0 * gy / (kLipSamples * r));
  const double max_slope = std::tan(max_tilt_rad < 0.0 ? cup.max_tilt_rad : max_tilt_rad);
  if (slope.norm() > max_slope) slope *= max_slope / slope.norm();

  // Parts inside the cup taller than its clearance push it up too.
  double inside = 0.0;
  const double step = 0.001, ri = r - cup.lip_band_m;
  for (double x = -ri; x <= ri; x += step)
    for (double y = -ri; y <= ri; y += step)
      if (x * x + y * y < ri * ri) inside = std::max(inside, board.height_at(to_board(x, y)));

  // Heights relative to the tilted cup; the lip's free edge sits at z_free.
  std::array<double, kLipSamples> hr{};
  double highest = -1e9;
  for (int i = 0; i < kLipSamples; ++i) {
    hr[i] = h[i] - r * (slope.x() * rg.c[i] + slope.y() * rg.s[i]);
    highest = std::max(highest, hr[i]);
  }
  const double z_free =
      std::max({lip_height_m, highest - cup.lip_compliance_m, inside - cup.interior_clearance_m});
  ChamberSeal out;
  out.rise_m = z_free - lip_height_m;
  out.highest_m = highest;
  out.touching = highest >= z_free && top > 0.0;

  // The lip drapes from each high point at most at its slope (two passes round
  // the ring each way close the circle).
  const double ds = kTwoPi * r / kLipSamples;
  const double drop = cup.lip_slope * ds;
  std::array<double, kLipSamples> lip{};
  for (int i = 0; i < kLipSamples; ++i) lip[i] = std::max(hr[i], z_free);
  for (int pass = 0; pass < 2 * kLipSamples; ++pass) {
    const int i = pass % kLipSamples, prev = (i + kLipSamples - 1) % kLipSamples;
    lip[i] = std::max(lip[i], lip[prev] - drop);
  }
  for (int pass = 2 * kLipSamples - 1; pass >= 0; --pass) {
    const int i = pass % kLipSamples, next = (i + 1) % kLipSamples;
    lip[i] = std::max(lip[i], lip[next] - drop);
  }
  for (int i = 0; i < kLipSamples; ++i)
    out.leak[rg.chamber[i]] += gap_conductance(std::min(lip[i] - hr[i], cup.max_gap_m), ds, cup);

  // Holes through the board inside the cup.
  const Vec2 centre = cup_xy_m;
  const double reach = r - 0.5 * cup.lip_band_m;
  const double tube = std::numbers::pi / (8.0 * cup.air_viscosity_pa_s * board.thickness_m);
  for (const Via& v : board.vias) {
    const Vec2 d = v.xy_m - centre;
    if (std::abs(d.x()) > reach + v.radius_m || std::abs(d.y()) > reach + v.radius_m) continue;
    if (d.norm() > reach + v.radius_m) continue;
    const double lx = cy * d.x() + sy * d.y(), ly = -sy * d.x() + cy * d.y();
    const double r4 = std::pow(v.radius_m, 4);
    out.leak[chamber_of(lx, ly)] +=
        std::min(cup.max_hole_conductance, cup.underside_factor * tube * r4);
  }

  // The walls along the tool axes: wall k (at angle k*90 deg... see below)
  // separates the chambers it lies between.
  std::array<double, 4> wall{};
  const double wall_z = z_free + cup.wall_recess_m;
  const double wds = r / 8.0;
  // Directions of the walls in the tool frame and the pair each separates,
  // in solve_chambers' order: 1-2 (-y), 2-3 (-x), 3-4 (+y), 4-1 (+x).
  const std::array<Vec2, 4> dirs{Vec2(0, -1), Vec2(-1, 0), Vec2(0, 1), Vec2(1, 0)};
  for (int k = 0; k < 4; ++k) {
    double sum = 0.0;
    for (int j = 0; j < 8; ++j) {
      const double t = (j + 0.5) * wds;
      const Vec2 p = dirs[k] * t;
      const double hs =
          board.height_at(to_board(p.x(), p.y())) - (slope.x() * p.x() + slope.y() * p.y());
      sum += gap_conductance(std::clamp(wall_z - hs, 0.0, cup.max_gap_m), wds, cup);
    }
    wall[k] = cup.wall_base_conductance + sum;
  }
  out.vacuum_pa = solve_chambers(out.leak, wall, cup);
  return out;
}

}  // namespace pickcell::sim::pcb

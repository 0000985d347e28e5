#pragma once
// The four-chamber seal, a pure function of the surface under the cup.
//
// The cup is pressed to a commanded lip height. Its lip follows the surface
// within its compliance: parts standing higher push the cup up (the shock
// absorber gives), the cup tilts a little to the surface's mean plane, and the
// lip's free edge drapes from every high point down at most at its slope. Where
// the surface lies below the lip a slit opens (laminar, gap cubed, until
// it is wide enough to be an orifice); a hole
// through the board inside the cup is a short tube (Poiseuille), throttled by
// the gap under the board. Each leak drains the chamber over it; leaks under
// the internal walls couple the chambers. The chambers draw from one manifold
// through small orifices, the manifold from the ejector through the hose. The
// vacuum per chamber is the solution of that flow network, so eq. 1's
// direction comes out of the geometry: a cup half on a flat IC holds more
// vacuum on the IC's side.

#include <array>

#include "pickcell/core/geometry.hpp"
#include "pickcell/drivers/sim/pcb/pcb_board.hpp"

namespace pickcell::sim::pcb {

/// The Smart Suction Cup and its vacuum supply.
struct SmartCupModel {
  double lip_radius_m = 0.012;
  double lip_band_m = 0.0015;                   ///< the lip's contact width: a slit's length
  double lip_compliance_m = 0.001;              ///< lip travel before the cup itself is pushed up
  double lip_slope = 0.3;                       ///< how steeply the free lip follows a drop
  double interior_clearance_m = 0.004;          ///< inside the cup: taller parts push the cup up
  double max_tilt_rad = 0.035;                  ///< what the shock absorber lets the cup tilt
  double lip_full_compression_n = 4.0;          ///< the pull that compresses the lip fully
  double wall_recess_m = 0.0002;                ///< internal walls end this short of the lip
  double source_vacuum_pa = 30000.0;            ///< ejector vacuum at no flow
  double line_conductance = 2.0e-8;             ///< m^3/(s Pa): hose, ejector to manifold
  double chamber_orifice_conductance = 2.0e-9;  ///< manifold to each chamber
  /// Chamber to neighbour on a flat surface: the walls stop short of it.
  double wall_base_conductance = 6.0e-9;
  double underside_factor = 0.3;  ///< a hole's flow through the gap under the board
  double max_hole_conductance = 1.0e-6;
  double max_gap_m = 0.002;  ///< past this a slit is an open window
  double air_viscosity_pa_s = 1.8e-5;
  double air_density_kg_per_m3 = 1.2;
  double discharge_coefficient = 0.6;
  double reference_drop_pa = 1000.0;  ///< where the orifice law is linearised
};

inline constexpr int kLipSamples = 128;

/// The result of one seal evaluation.
struct ChamberSeal {
  std::array<double, 4> vacuum_pa{};  ///< chamber N at N-1, noise-free
  std::array<double, 4> leak{};       ///< leak conductance to atmosphere per chamber
  double rise_m = 0.0;    ///< how far the surface pushed the cup above the commanded height
  bool touching = false;  ///< any of the lip is on the board
  /// The highest point under the lip, relative to the tilted cup (where an
  /// uncompressed lip would touch first).
  double highest_m = 0.0;
};

/// The seal of a cup centred at `cup_xy_m` (board frame) with its tool x axis
/// at `cup_yaw_rad` (board frame), the lip commanded to `lip_height_m` above
/// the station surface.
/// `max_tilt_rad` below zero is the cup's own limit; a board hanging from the
/// cup is free to tilt onto it (a larger limit).
ChamberSeal seal_chambers(const PcbBoard& board, const Vec2& cup_xy_m, double cup_yaw_rad,
                          double lip_height_m, const SmartCupModel& cup,
                          double max_tilt_rad = -1.0);

/// The chamber vacuum with nothing under the cup (lifted off, or in the air).
std::array<double, 4> open_cup_vacuum(const SmartCupModel& cup);

/// The vacuum per chamber from the leaks (the flow network alone).
std::array<double, 4> solve_chambers(const std::array<double, 4>& leak,
                                     const std::array<double, 4>& wall, const SmartCupModel& cup);

}  // namespace pickcell::sim::pcb

#pragma once
// The simulated PCB station: a board on a table or a belt (now and then with
// a second one lying partly on it), the smart cup, its chamber sensors, the
// robot's payload reading, the belt's encoder and a top-down colour camera. It
// knows tool poses, time and the belt, never strategies or recipes.

#include <array>
#include <cstdint>
#include <functional>
#include <opencv2/core/mat.hpp>
#include <optional>
#include <random>

#include "pickcell/core/ports/color_camera.hpp"
#include "pickcell/drivers/sim/pcb/belt_drag.hpp"
#include "pickcell/drivers/sim/pcb/chamber_seal.hpp"
#include "pickcell/drivers/sim/pcb/pcb_board.hpp"

namespace pickcell::sim::pcb {

/// The station and its devices.
struct PcbSceneConfig {
  Vec2 belt_velocity = Vec2::Zero();  ///< base frame; zero for a table
  double sensor_noise_pa = 3.0;       ///< per sample, Gaussian
  double sensor_rate_hz = 100.0;
  std::int32_t encoder_pulses_per_rev = 2000;
  double encoder_roller_diameter_m = 0.05;
  double camera_m_per_px = 0.0005;
  Vec2 camera_centre_m = Vec2(0.5, 0.0);  ///< base-frame point at the image centre
  double camera_error_m = 0.0015;         ///< hand-eye calibration error (1 sigma per axis)
  /// How far the surface under the board lies from its calibrated height
  /// (1 sigma, per trial): a belt sags and varies in thickness, a table does not.
  double surface_height_error_m = 0.0;
  double lift_acceleration_m_per_s2 = 5.0;       ///< the ΔH lift's start
  double next_move_acceleration_m_per_s2 = 8.0;  ///< the start of the arm's next move
  double transport_acceleration_m_per_s2 = 8.0;  ///< the swing to the bin
  double peel_factor = 0.25;                     ///< extra hold for an off-centre board's moment
  /// Boards from a dump or a feeder sometimes overlap: the share of scenes
  /// with a second board lying partly on the first (the trial harness draws
  /// it from the seed; the world only carries it).
  double stacked_board_share = 0.05;
  double board_on_board_friction = 0.35;  ///< solder mask on solder mask or on parts
  double payload_noise_kg = 0.002;        ///< the robot's payload reading, per sample (1 sigma)
  SmartCupModel cup;
  DragModel drag;
};

/// A second board lying on the first, partly over its edge: where it lies in
/// the first board's frame. It rests on the first board's highest point under
/// it, flat, and moves with it on the station.
struct RestingBoard {
  PcbBoard board;
  BoardPose on_first;  ///< its pose in the first board's frame
};

class PcbWorld {
 public:
  PcbWorld(const PcbSceneConfig& config, PcbBoard board, const BoardPose& pose, std::uint64_t seed);

  /// Lays `second` on the board before anything else happens. The cup then
  /// feels both (the second's surface where it lies over the first), the
  /// camera sees both, and a lift may bring both up (see lift()).
  void lay_second_board(RestingBoard second);
  const std::optional<RestingBoard>& second_board() const { return second_; }

  double now_s() const { return t_s_; }
  /// Lets time pass with the cup off the board: the belt carries the board.
  void advance(double dt_s);
  std::int64_t encoder_count() const;

  /// Presses the cup (tool x axis at `cup_yaw_rad`, base frame) at `cup_xy_m`
  /// with its lip at `lip_height_m` for `duration_s`, the cup moving at
  /// `cup_velocity` meanwhile; returns each chamber's mean reading over the
  /// pause (noise included). Afterwards the cup stays down where it ended.
  std::array<double, 4> press(const Vec2& cup_xy_m, double cup_yaw_rad, double lip_height_m,
                              double duration_s, const Vec2& cup_velocity);
  /// Lifts the cup off the station over `duration_s`. Off the station the
  /// lip keeps only the compression the suction gives; the board comes up if
  /// that seal's pull beats its weight, the lift's acceleration and the peel
  /// of an off-centre board, and stays on for the arm's next move only if it
  /// also beats that move's acceleration. Returns the reading at the top.
  /// With a second board: a lip wholly on it lifts it alone; otherwise the
  /// cup lifts the first board, and the second comes up with it when the lip
  /// is partly on it, or when it rests on it (its centre of mass over the
  /// first board's outline) and the hanging board's tilt stays inside the
  /// friction angle. The weight the cup must hold is the sum of what comes
  /// up. A loose board riding along slides off at the arm's next move when
  /// that move's acceleration beats the friction.
  std::array<double, 4> lift(double duration_s);
  /// How many boards the last lift brought up, at its top (0, 1 or 2).
  int boards_lifted() const { return boards_lifted_; }
  /// What hangs from the cup now (kg): the robot's payload, noise-free.
  double hanging_mass_kg() const;
  /// The robot's payload reading (tool force along base z over g, minus the
  /// gripper's own): hanging_mass_kg() with sensor noise from a stream of its
  /// own, so that reading it changes nothing else.
  double payload_kg();
  /// Carries a lifted board to the bin; false if it drops on the way.
  bool transport();
  /// transport() over time, for a trace: `duration_s` of the carry, the arm
  /// accelerating over its first `accelerate_s`. Returns transport()'s
  /// verdict; a board that does not hold drops at the start (it did not
  /// survive the lift's end) or halfway through the acceleration, and the
  /// chambers read the open cup from then on.
  bool carry(double duration_s, double accelerate_s);
  /// The valves close over `duration_s`: the cup lets go of whatever it holds.
  void release(double duration_s);
  /// Whether the board hangs from the cup (it goes where the cup goes next).
  bool board_lifted() const { return lifted_; }

  /// What the chambers hold now, one noisy sample each: the seal while the
  /// cup is down or a board hangs from it, the open cup otherwise.
  std::array<double, 4> chamber_vacuum_now();

  /// Hears every chamber sample the sensors take, as (world time, vacuum):
  /// the pause's samples that press() averages, then samples at the sensor
  /// rate through lift() and carry(). The extra samples draw their noise from
  /// a stream of their own, so a world with a tap runs exactly as one without.
  using ChamberTap = std::function<void(double t_s, const std::array<double, 4>& vacuum_pa)>;
  void set_chamber_tap(ChamberTap tap) { tap_ = std::move(tap); }

  /// A top view of the station as the camera sees it, with the calibration
  /// the cell was given (which differs from the truth by the hand-eye error).
  cv::Mat render(PlaneCalibration& calibration) const;
  /// The calibration the cell was given.
  PlaneCalibration calibration() const;

  const PcbBoard& board() const { return board_; }
  /// What the cup feels: the board, or both boards where a second lies on it
  /// (the first board's frame).
  const PcbBoard& surface() const { return second_ ? surface_ : board_; }
  const BoardPose& board_pose() const { return pose_; }
  const PcbSceneConfig& config() const { return config_; }

 private:
  std::array<double, 4> noisy(const std::array<double, 4>& p);
  /// Noise for the tap's extra samples, from trace_rng_.
  std::array<double, 4> traced(const std::array<double, 4>& p);
  /// What the chambers hold with the cup off the station.
  std::array<double, 4> held_or_open() const;
  bool transport_holds(double acceleration_m_per_s2) const;
  /// The cup's pull needed to hold what hangs at `acceleration_m_per_s2`.
  double hold_needed_n(double acceleration_m_per_s2) const;
  /// Rebuilds surface_ from the two boards.
  void compose();

  PcbSceneConfig config_;
  PcbBoard board_;
  BoardPose pose_;
  std::mt19937_64 rng_;
  std::mt19937_64 trace_rng_;
  ChamberTap tap_;
  Vec2 camera_offset_m_;
  double surface_drop_m_ = 0.0;  ///< the surface this much below its calibrated height
  double t_s_ = 0.0;
  double belt_travel_m_ = 0.0;
  ChamberSeal last_seal_;
  Vec2 cup_board_xy_ = Vec2::Zero();
  Vec2 last_cup_xy_m_ = Vec2::Zero();
  double last_yaw_board_rad_ = 0.0;
  double last_lip_height_m_ = 0.0;  ///< where the cup last came down, base frame
  bool lifted_ = false;
  bool cup_down_ = false;

  std::optional<RestingBoard> second_;
  PcbBoard surface_;
  std::mt19937_64 payload_rng_;
  bool gripped_second_ = false;  ///< the lip was wholly on the second board
  bool second_up_ = false;       ///< the second board hangs with the first
  int boards_lifted_ = 0;
  /// What hangs from the cup: its mass, and its centre of mass's distance
  /// from the cup's axis (the peel's lever).
  double hanging_kg_ = 0.0;
  double hanging_lever_m_ = 0.0;
};

}  // namespace pickcell::sim::pcb

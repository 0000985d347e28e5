#pragma once
// The simulated meat cell: a box of pieces, the gripper's three cups, their
// vacuum, and the forces of lifting and carrying. Outcomes come only from these
// mechanisms (meat paper, Fig. 6 and Table I):
//  - seal: the surface under each cup rim against what the lip follows under its
//    contact force and vacuum; ridges higher than that leave leak channels, a rim
//    off the meat leaves an open one;
//  - vacuum: ejector flow against orifice leak flow into the cup volume;
//  - holding: vacuum × effective area × a peel factor for soft meat;
//  - lift: each cup carries its share of the lifted weight, the inertial load,
//    and the suction of the air-tight pocket under its strip of the piece, which
//    builds with lift speed until the strip has risen far enough to vent. A
//    strip lifted by tilting (the rolling lift) vents from its open edge; a strip
//    beside a vented one vents sooner. A vertical lift pulls all three at once;
//  - FML: when the pockets pull harder than what holds the piece below down,
//    while the cups hold, the piece below comes along;
//  - transfer: acceleration and the swing of the overhanging sheet.
//
// The world knows no phases and no strategies: it reacts to tool poses and
// valve commands. Deterministic for a seed.

#include <array>
#include <cstdint>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "pickcell/core/gripper.hpp"
#include "pickcell/core/ports/camera.hpp"
#include "pickcell/core/ports/robot_arm.hpp"
#include "pickcell/core/ports/vacuum_system.hpp"
#include "pickcell/core/recipe.hpp"
#include "pickcell/drivers/sim/product_physics.hpp"
#include "pickcell/drivers/sim/synthetic_cloud.hpp"

namespace pickcell::sim {

/// Physical constants of the simulated hardware.
struct SimHardware {
  double atmosphere_pa = 101325.0;
  double air_density_kg_per_m3 = 1.2;
  double orifice_discharge = 0.6;
  double ejector_max_vacuum_pa = 80e3;
  double ejector_free_flow_m3_per_s = 1.2e-3;  ///< 72 l/min of free air per cup
  double cup_volume_m3 = 0.5e-3;               ///< bellows and hose
  /// With its supply air gone, a venturi ejector without a non-return valve lets
  /// atmosphere back through its nozzle into an open cup line.
  double ejector_backflow_m2 = 1.5e-5;
  double micro_leak_m2 = 2e-7;  ///< a perfect seal still leaks a little
  double open_leak_m2 = 4e-4;   ///< cup off the surface
  double bellows_stiffness_n_per_m = 3000.0;
  double lip_compliance_m = 0.003;        ///< ridge height the lip follows unloaded
  double lip_compliance_per_n = 3.3e-5;   ///< more under contact force (3 mm at 92 N)
  double lip_compliance_per_pa = 3.3e-8;  ///< and as vacuum draws the meat in (2 mm at 60 kPa)
  double effective_area_fraction = 0.8;
  double meat_peel_factor = 0.35;           ///< soft meat peels before it slides
  double pocket_max_suction_pa = 5.0e3;     ///< air-tight pocket at fast separation
  double pocket_half_speed_m_per_s = 0.05;  ///< separation speed for half of it
  double pocket_vent_rise_m = 0.015;        ///< rise at which a strip has vented
  double neighbour_vent_factor = 0.4;       ///< vents sooner beside a vented strip
  double tilt_vent_rad = 0.35;              ///< tilt that vents a strip from its edge
  double swing_factor = 20.0;               ///< dynamic peel of the swinging sheet
  /// Peel at the cup edges from the sheet hanging beside and between the cups,
  /// as a share of the lifted weight (times the product's floppiness).
  double peel_share = 0.3;
  /// How much sealing each piece that lay on a lower piece adds to its pocket.
  double pressed_seal_gain = 1.0;
  double sensor_noise_pa = 250.0;
  double payload_noise_kg = 0.03;
  double grip_vacuum_pa = 5e3;    ///< a cup at this vacuum holds the piece
  double lift_complete_m = 0.05;  ///< hanging free this high: the lift is done
};

/// Hooks for fault tests, in cell time.
struct FaultPlan {
  static constexpr double kNever = std::numeric_limits<double>::infinity();
  double vacuum_supply_loss_at_s = kNever;
  double sensor_dropout_from_s = kNever;
  double sensor_dropout_until_s = kNever;
  double protective_stop_at_s = kNever;
  bool camera_timeout_next = false;
};

/// What the world's configuration holds.
struct SimConfig {
  std::uint64_t seed = 1;
  ProductKind product = ProductKind::kBelly;
  int pieces_per_box = 6;
  double sample_rate_hz = 500.0;
  SimHardware hardware;
  /// Gripper geometry and piston pressure (the recipe's settings apply them).
  GripperSpec gripper;
  SurfaceSampling camera;
  /// Box: the floor's centre in the base frame; the belt lies beyond +x.
  Vec3 box_center_m = Vec3(0.0, 0.0, 0.0);
  double belt_min_x_m = 0.5;
};

/// The sim's own verdict on a pick, from the mechanisms above. Kept apart from
/// the signals the cycle records.
struct GroundTruth {
  enum class Outcome { kNone, kS, kFL, kFM, kFML };
  Outcome outcome = Outcome::kNone;
  int cup = -1;        ///< the cup that failed first, when one did
  double t_s = 0.0;    ///< when
  std::string reason;  ///< e.g. "cup 2 never sealed: leak 31 mm2 over a 7 mm ridge"
};
std::string_view to_string(GroundTruth::Outcome outcome);

/// The simulated world. Not thread-safe: one cycle drives it.
class SimWorld {
 public:
  explicit SimWorld(SimConfig config);

  double now_s() const { return t_s_; }
  double sample_period_s() const { return 1.0 / config_.sample_rate_hz; }
  FaultPlan& faults() { return faults_; }
  const SimConfig& config() const { return config_; }
  /// Applies a recipe's gripper settings (spacing, cup size, piston pressure).
  void set_gripper(const GripperSpec& gripper) { config_.gripper = gripper; }

  /// The tool pose the robot twin commands this tick, and its acceleration.
  void set_tool(const Pose& X_base_tool, const Vec3& acceleration_m_per_s2);
  const Pose& tool() const { return X_base_tool_; }
  /// Advances the physics by one sample period.
  void step();

  void set_valve(std::size_t cup, bool on);
  void blow_off(std::size_t cup);
  void drain_samples(std::vector<VacuumSample>& out);
  /// Every sample is also pushed here as it is taken (see VacuumSystem::set_live_tap).
  void set_live_tap(BoundedQueue<VacuumSample>* tap) { live_tap_ = tap; }
  void drain_payload(std::vector<PayloadSample>& out);
  double payload_kg() const;

  /// A top-down capture of the top piece; starts a new pick for the ground truth.
  CameraFrame capture();
  /// The verdict on the last pick (kNone while it is still going on).
  GroundTruth ground_truth() const { return truth_; }
  std::size_t pieces_left() const { return stack_.size(); }
  /// Mass of the current top piece (kg), for tests.
  double top_piece_mass_kg() const;

 private:
  struct Piece {
    SyntheticPiece shape;
    Pose X_base_piece;
    double mass_kg = 0.0;
    double area_m2 = 0.0;
    double underside_seal = 0.3;  ///< this piece's air-tight fraction at reference squeeze
    double top_bound_z = 0.0;     ///< no point of its surface lies higher
  };
  enum class PieceState { kResting, kPeeling, kCarried };
  struct Cup {
    bool valve = false;
    double blow_until_s = -1.0;
    double vacuum_pa = 0.0;
    double leak_m2 = 0.0;
    double contact_force_n = 0.0;
    double compression_m = 0.0;  ///< how far the surface pushes the cup back
    bool gripping = false;
    bool ever_gripped = false;
    bool lost = false;           ///< let go of the piece after gripping it
    double rim_z_at_grip = 0.0;  ///< tool-extended rim height when the grip began
    double compression_at_grip = 0.0;
    double rise_m = 0.0;  ///< how far its strip of the piece has risen
    double rise_speed_m_per_s = 0.0;
    bool strip_vented = false;
    double worst_excess_m = 0.0;  ///< tallest ridge beyond what the lip follows
    // The seal is recomputed only when the tool moved or the vacuum changed.
    Pose seal_tool_pose = Pose(Eigen::Translation3d(0.0, 0.0, 1e9));
    double seal_vacuum_pa = -1.0;
  };

  void refill_box();
  Piece make_piece(int index, double base_z);
  double piece_height_at(const Piece& piece, const Vec2& xy_base, bool* on_meat) const;
  void update_contact(std::size_t i, const Vec3& rim_center);
  void update_vacuum(std::size_t i);
  void update_loads();
  void fail_cup(std::size_t i, const std::string& why);
  void settle_pick();
  void record(GroundTruth::Outcome outcome, int cup, std::string reason);

  SimConfig config_;
  FaultPlan faults_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> unit_noise_{0.0, 1.0};
  double t_s_ = 0.0;
  double next_sample_s_ = 0.0;
  Pose X_base_tool_ = Pose::Identity();
  Vec3 acceleration_ = Vec3::Zero();
  std::vector<Piece> stack_;  ///< bottom first; back() is the top piece
  int pieces_made_ = 0;
  PieceState state_ = PieceState::kResting;
  bool lower_piece_attached_ = false;
  double carried_rise_m_ = 0.0;
  double grasp_squeeze_n_ = 0.0;
  std::array<Cup, kCupCount> cups_{};
  std::vector<VacuumSample> samples_;
  BoundedQueue<VacuumSample>* live_tap_ = nullptr;
  std::vector<PayloadSample> payload_samples_;
  double payload_kg_ = 0.0;
  GroundTruth truth_;
  bool pick_open_ = false;
  bool touched_with_vacuum_ = false;
  bool lift_done_ = false;  ///< the piece has hung free lift_complete_m high  ///< a cup met the
                            ///< piece with its valve open
};

}  // namespace pickcell::sim

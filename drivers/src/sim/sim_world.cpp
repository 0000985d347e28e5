#include "pickcell/drivers/sim/sim_world.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>

namespace pickcell::sim {
namespace {

constexpr double kGravity = 9.81;
constexpr double kDensity_kg_per_m3 = 1050.0;
constexpr int kRimSamples = 24;
constexpr double kBlowOffRate_pa_per_s = 2000e3;  // positive pressure vents the cup in ~40 ms
constexpr double kBoxMass_kg = 25.0;  // a meat box with its liner, standing in its station
/// Piston force at the paper's 1.15 bar, per cup: the squeeze the seal fractions refer to.
constexpr double kReferencePistonForce_n = 1.15e5 * std::numbers::pi * 0.25 * 0.032 * 0.032;

std::uint64_t mix(std::uint64_t a, std::uint64_t b) {
  std::uint64_t x = a * 0x9E3779B97F4A7C15ULL + b + 0x632BE59BD9B4E019ULL;
  x ^= x >> 31;
  x *= 0xBF58476D1CE4E5B9ULL;
  return x ^ (x >> 29);
}

double polygon_area(const SyntheticPiece& shape) {
  double area = std::abs(signed_area(shape.outline));
  for (const Polygon2& hole : shape.holes) area -= std::abs(signed_area(hole));
  return area;
}

std::string mm(double m) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.1f mm", m * 1e3);
  return buffer;
}

}  // namespace

std::string_view to_string(GroundTruth::Outcome outcome) {
  switch (outcome) {
    case GroundTruth::Outcome::kNone:
      return "none";
    case GroundTruth::Outcome::kS:
      return "S";
    case GroundTruth::Outcome::kFL:
      return "FL";
    case GroundTruth::Outcome::kFM:
      return "FM";
    case GroundTruth::Outcome::kFML:
      return "FML";
  }
  return "none";
}

SimWorld::SimWorld(SimConfig config) : config_(std::move(config)), rng_(mix(config_.seed, 0)) {
  refill_box();
}

SimWorld::Piece SimWorld::make_piece(int index, double base_z) {
  const ProductPhysics physics = product_physics(config_.product);
  SyntheticCloudOptions options;
  options.shape = physics.shape;
  options.seed = mix(config_.seed, static_cast<std::uint64_t>(index) + 1);
  Piece piece;
  piece.shape = make_synthetic_piece(options);
  piece.shape.thickness_m = physics.thickness_m;
  for (auto& ridge : piece.shape.ridges) ridge.amplitude_m *= physics.ridge_scale;

  std::mt19937_64 rng(options.seed ^ 0x5DEECE66DULL);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  std::lognormal_distribution<double> spread(0.0, 0.6);
  const double yaw = 0.25 * unit(rng) + (unit(rng) > 0.0 ? std::numbers::pi : 0.0);
  piece.X_base_piece = Eigen::Translation3d(config_.box_center_m.x() + 0.04 * unit(rng),
                                            config_.box_center_m.y() + 0.04 * unit(rng), base_z) *
                       Eigen::AngleAxisd(yaw, Vec3::UnitZ());
  piece.area_m2 = polygon_area(piece.shape);
  piece.mass_kg = piece.area_m2 * physics.thickness_m * kDensity_kg_per_m3;
  piece.underside_seal = std::min(0.9, physics.underside_seal_fraction * spread(rng));
  piece.top_bound_z = base_z + piece.shape.thickness_m;
  for (const auto& ridge : piece.shape.ridges)
    piece.top_bound_z += std::max(0.0, ridge.amplitude_m);
  return piece;
}

void SimWorld::refill_box() {
  stack_.clear();
  double base_z = config_.box_center_m.z();
  for (int k = 0; k < config_.pieces_per_box; ++k) {
    stack_.push_back(make_piece(pieces_made_++, base_z));
    base_z += stack_.back().shape.thickness_m;
  }
}

double SimWorld::top_piece_mass_kg() const { return stack_.empty() ? 0.0 : stack_.back().mass_kg; }

double SimWorld::piece_height_at(const Piece& piece, const Vec2& xy_base, bool* on_meat) const {
  const Vec3 local = piece.X_base_piece.inverse() * Vec3(xy_base.x(), xy_base.y(), 0.0);
  const double base_z = piece.X_base_piece.translation().z();
  const bool inside = piece.shape.inside(local.head<2>());
  if (on_meat) *on_meat = inside;
  return inside ? base_z + piece.shape.surface_height(local.x(), local.y()) : base_z;
}

void SimWorld::set_tool(const Pose& X_base_tool, const Vec3& acceleration_m_per_s2) {
  X_base_tool_ = X_base_tool;
  acceleration_ = acceleration_m_per_s2;
}

void SimWorld::set_valve(std::size_t cup, bool on) { cups_.at(cup).valve = on; }

void SimWorld::blow_off(std::size_t cup) {
  cups_.at(cup).blow_until_s = t_s_ + 0.1;
  cups_.at(cup).valve = false;
}

void SimWorld::update_contact(std::size_t i, const Vec3& rim_center) {
  Cup& cup = cups_[i];
  const SimHardware& hw = config_.hardware;
  const GripperSpec& g = config_.gripper;
  const Piece& piece = stack_.back();
  const Vec2 center_tool = g.cup_centers_tool()[i];

  // Cheap exits: the tool and vacuum are as they were (the seal is too), or the
  // whole cup is above the highest point of the piece.
  if (cup.seal_tool_pose.isApprox(X_base_tool_, 1e-12) &&
      std::abs(cup.vacuum_pa - cup.seal_vacuum_pa) < 500.0) {
    return;
  }
  cup.seal_tool_pose = X_base_tool_;
  cup.seal_vacuum_pa = cup.vacuum_pa;
  const double reach = 0.5 * std::max(g.cup.major_axis_m, g.cup.minor_axis_m);
  const double tilt_sin =
      std::sqrt(std::max(0.0, 1.0 - std::pow(X_base_tool_.rotation().col(2).z(), 2)));
  if (!cup.gripping && rim_center.z() - reach * tilt_sin > piece.top_bound_z) {
    cup.leak_m2 = hw.open_leak_m2;
    cup.contact_force_n = 0.0;
    cup.compression_m = 0.0;
    return;
  }

  // Surface under 24 rim points, and how far each pushes the cup back.
  std::array<Vec3, kRimSamples> rim_local;  // tool x, y and surface height
  std::array<bool, kRimSamples> on_meat;
  double compression = -1.0;
  for (int k = 0; k < kRimSamples; ++k) {
    const double t = 2.0 * std::numbers::pi * k / kRimSamples;
    const Vec2 r = center_tool + Vec2(0.5 * g.cup.minor_axis_m * std::cos(t),
                                      0.5 * g.cup.major_axis_m * std::sin(t));
    const Vec3 rim_base = X_base_tool_ * Vec3(r.x(), r.y(), 0.0);
    bool meat = false;
    const double h = piece_height_at(piece, rim_base.head<2>(), &meat);
    on_meat[k] = meat;
    rim_local[k] = Vec3(r.x(), r.y(), h);
    compression = std::max(compression, h - rim_base.z());
  }
  compression =
      std::max(compression, piece_height_at(piece, rim_center.head<2>(), nullptr) - rim_center.z());
  // A gripping cup holds the meat to its lip: only pressing it harder than when
  // the grip began re-seats it (the rolling lift's lowered end); rising does not
  // open it.
  if (cup.gripping && compression <= cup.compression_at_grip) return;
  if (compression <= 0.0) {
    cup.leak_m2 = hw.open_leak_m2;
    cup.contact_force_n = 0.0;
    cup.compression_m = 0.0;
    return;
  }
  cup.compression_m = compression;
  // Bellows and piston in series: the bellows spring compresses until it
  // matches the piston's pressure force, then the piston gives.
  cup.contact_force_n = std::min(hw.bellows_stiffness_n_per_m * compression, g.piston.force_n());
  if (compression > g.cup.bellows_stroke_m + g.piston.stroke_m)
    cup.contact_force_n *= 4.0;  // bottomed out

  // The bellows tilt to the mean plane of the surface under the rim; what is
  // left are ridges and folds the lip has to follow.
  Eigen::Matrix3d normal = Eigen::Matrix3d::Zero();
  Vec3 rhs = Vec3::Zero();
  int meat_points = 0;
  for (int k = 0; k < kRimSamples; ++k) {
    if (!on_meat[k]) continue;
    const Vec3 row(1.0, rim_local[k].x(), rim_local[k].y());
    normal += row * row.transpose();
    rhs += row * rim_local[k].z();
    ++meat_points;
  }
  Vec3 plane = Vec3::Zero();
  if (meat_points >= 3) plane = normal.ldlt().solve(rhs);
  const double compliance = hw.lip_compliance_m + hw.lip_compliance_per_n * cup.contact_force_n +
                            hw.lip_compliance_per_pa * cup.vacuum_pa;
  const double segment =
      std::numbers::pi * 0.25 * (g.cup.major_axis_m + g.cup.minor_axis_m) * 2.0 / kRimSamples;
  double leak = hw.micro_leak_m2;
  double worst = 0.0;
  for (int k = 0; k < kRimSamples; ++k) {
    const double fit = plane.x() + plane.y() * rim_local[k].x() + plane.z() * rim_local[k].y();
    // Off the meat, the lip hangs over the piece's edge: the gap is the drop to what is below.
    const double deviation = on_meat[k] && meat_points >= 3 ? std::abs(rim_local[k].z() - fit)
                                                            : stack_.back().shape.thickness_m;
    const double excess = deviation - compliance;
    if (excess > 0.0) leak += 0.5 * excess * segment;  // a triangular channel under the lip
    worst = std::max(worst, excess);
  }
  cup.leak_m2 = std::min(leak, hw.open_leak_m2);
  cup.worst_excess_m = worst;
}

void SimWorld::update_vacuum(std::size_t i) {
  Cup& cup = cups_[i];
  const SimHardware& hw = config_.hardware;
  const double dt = sample_period_s();
  if (t_s_ < cup.blow_until_s) {
    cup.vacuum_pa = std::max(0.0, cup.vacuum_pa - kBlowOffRate_pa_per_s * dt);
    return;
  }
  const double supply =
      t_s_ < faults_.vacuum_supply_loss_at_s ? hw.ejector_free_flow_m3_per_s : 0.0;
  const double gain = hw.atmosphere_pa / hw.cup_volume_m3 * dt;
  const double backflow = cup.valve && supply == 0.0 ? hw.ejector_backflow_m2 : 0.0;
  const double leak_coeff =
      hw.orifice_discharge * (cup.leak_m2 + backflow) * std::sqrt(2.0 / hw.air_density_kg_per_m3);
  // Implicit step (the leak makes the equation stiff): solve
  //   p' = p + gain * (ejector(p') - leak(p'))  for p' by bisection; the right
  // side falls as p' rises, so there is one root.
  auto residual = [&](double p_next) {
    const double ejector =
        cup.valve ? supply * std::max(0.0, 1.0 - p_next / hw.ejector_max_vacuum_pa) : 0.0;
    const double leak = leak_coeff * std::sqrt(std::max(0.0, p_next));
    return p_next - cup.vacuum_pa - gain * (ejector - leak);
  };
  double lo = 0.0;
  double hi = std::max(cup.vacuum_pa, hw.ejector_max_vacuum_pa);
  if (residual(lo) >= 0.0) {
    cup.vacuum_pa = 0.0;
    return;
  }
  for (int iteration = 0; iteration < 26; ++iteration) {  // to 1e-3 Pa
    const double mid = 0.5 * (lo + hi);
    (residual(mid) > 0.0 ? hi : lo) = mid;
  }
  cup.vacuum_pa = 0.5 * (lo + hi);
}

void SimWorld::record(GroundTruth::Outcome outcome, int cup, std::string reason) {
  if (!pick_open_) return;
  // FML overrides an earlier cup failure; otherwise the first failure stands.
  const bool first = truth_.outcome == GroundTruth::Outcome::kNone;
  if (first || outcome == GroundTruth::Outcome::kFML) {
    if (!first && truth_.outcome == GroundTruth::Outcome::kFML) return;
    truth_.outcome = outcome;
    truth_.cup = cup;
    truth_.t_s = t_s_;
    truth_.reason = std::move(reason);
  }
}

void SimWorld::fail_cup(std::size_t i, const std::string& why) {
  Cup& cup = cups_[i];
  cup.gripping = false;
  cup.lost = true;
  cup.leak_m2 = config_.hardware.open_leak_m2;
  const bool lifted = lift_done_;
  record(lifted ? GroundTruth::Outcome::kFM : GroundTruth::Outcome::kFL, static_cast<int>(i),
         "cup " + std::to_string(i) + " lost vacuum " +
             (lifted ? "during the motion" : "during the lift") + ": " + why);
}

void SimWorld::update_loads() {
  const SimHardware& hw = config_.hardware;
  const GripperSpec& g = config_.gripper;
  const ProductPhysics physics = product_physics(config_.product);
  const Piece& piece = stack_.back();
  const double area_eff = hw.effective_area_fraction * std::numbers::pi * 0.25 *
                          g.cup.major_axis_m * g.cup.minor_axis_m;

  int holding = 0;
  for (const Cup& cup : cups_) holding += cup.gripping ? 1 : 0;
  if (holding == 0) return;
  auto hold_n = [&](const Cup& cup) { return cup.vacuum_pa * area_eff * hw.meat_peel_factor; };

  const double tilt = std::acos(std::clamp(X_base_tool_.rotation().col(2).z(), -1.0, 1.0));
  if (state_ == PieceState::kPeeling) {
    // The air-tight fraction grows with the squeeze of the pistons at the grasp.
    const double squeeze = grasp_squeeze_n_ / (kCupCount * kReferencePistonForce_n);
    const double sealed =
        std::min(0.95, piece.underside_seal * std::pow(std::max(squeeze, 0.0), 0.7));
    const double strip_area = piece.area_m2 / kCupCount;
    std::array<double, kCupCount> pocket_n{};
    double pocket_total = 0.0;
    double lifted_fraction = 0.0;
    for (std::size_t i = 0; i < kCupCount; ++i) {
      Cup& cup = cups_[i];
      const bool neighbour_vented =
          (i > 0 && cups_[i - 1].strip_vented) || (i + 1 < kCupCount && cups_[i + 1].strip_vented);
      const double vent_rise =
          hw.pocket_vent_rise_m * (neighbour_vented ? hw.neighbour_vent_factor : 1.0);
      lifted_fraction += std::clamp(cup.rise_m / hw.pocket_vent_rise_m, 0.0, 1.0) / kCupCount;
      if (cup.strip_vented || cup.rise_m <= 0.0) continue;
      if (cup.rise_m >= vent_rise) {
        cup.strip_vented = true;
        continue;
      }
      // How enclosed this strip's pocket is: a strip beside a vented one, or an
      // end strip peeled up by tilting, lets air in from that side.
      double enclosure = neighbour_vented ? hw.neighbour_vent_factor : 1.0;
      if (i != 1) enclosure *= std::max(0.0, 1.0 - tilt / hw.tilt_vent_rad);
      // Suction grows with the strip's separation speed: air has to flow in
      // through the thin gap.
      const double v = cup.rise_speed_m_per_s;
      const double suction =
          hw.pocket_max_suction_pa * sealed * v / (v + hw.pocket_half_speed_m_per_s);
      pocket_n[i] = enclosure * suction * strip_area;
      pocket_total += pocket_n[i];
    }
    const double weight = piece.mass_kg * kGravity * lifted_fraction;
    for (std::size_t i = 0; i < kCupCount; ++i) {
      Cup& cup = cups_[i];
      if (!cup.gripping) continue;
      const double peel = physics.floppiness * hw.peel_share * weight;
      const double load = (weight + peel) / holding + pocket_n[i];
      if (load > hold_n(cup) && cup.valve) {
        fail_cup(i, "load " + std::to_string(static_cast<int>(load)) + " N over holding " +
                        std::to_string(static_cast<int>(hold_n(cup))) + " N (pocket " +
                        std::to_string(static_cast<int>(pocket_n[i])) + " N)");
      }
    }
    // What holds the object below down: its weight and, for a piece, its own
    // air-tight pocket against what lies below it, which the pieces above have
    // pressed flat (more sealed the deeper it lies). The box has only its weight.
    if (!lower_piece_attached_ && pocket_total > 0.0) {
      const bool box_below = stack_.size() < 2;
      double hold_down = kBoxMass_kg * kGravity;
      if (!box_below) {
        const Piece& below = stack_[stack_.size() - 2];
        // Pressed by every piece that lay on it when the box was full.
        const double above_when_full =
            static_cast<double>(config_.pieces_per_box) - static_cast<double>(stack_.size() - 1);
        const double pressed = 1.0 + hw.pressed_seal_gain * std::max(1.0, above_when_full);
        const double below_sealed = std::min(0.95, below.underside_seal * pressed);
        double speed = 0.0;
        for (const Cup& cup : cups_) speed = std::max(speed, cup.rise_speed_m_per_s);
        hold_down = below.mass_kg * kGravity + hw.pocket_max_suction_pa * below_sealed * speed /
                                                   (speed + hw.pocket_half_speed_m_per_s) *
                                                   below.area_m2;
      }
      bool cups_hold = true;
      for (const Cup& cup : cups_) cups_hold = cups_hold && (!cup.ever_gripped || cup.gripping);
      if (pocket_total > hold_down && cups_hold) {
        lower_piece_attached_ = true;
        record(GroundTruth::Outcome::kFML, -1,
               std::string(box_below ? "the box" : "the piece below") +
                   " came along: pocket suction " + std::to_string(static_cast<int>(pocket_total)) +
                   " N over " + std::to_string(static_cast<int>(hold_down)) + " N holding it down");
      }
    }
    payload_kg_ = (weight + pocket_total) / kGravity;
    bool all_vented = true;
    for (const Cup& cup : cups_) all_vented = all_vented && (cup.strip_vented || !cup.gripping);
    if (all_vented || lower_piece_attached_) state_ = PieceState::kCarried;
    return;
  }

  if (state_ == PieceState::kCarried) {
    const double below = lower_piece_attached_
                             ? (stack_.size() < 2 ? kBoxMass_kg : stack_[stack_.size() - 2].mass_kg)
                             : 0.0;
    const double mass = piece.mass_kg + below;
    const double vertical = mass * (kGravity + acceleration_.z());
    const double horizontal = acceleration_.head<2>().norm();
    const double swing = hw.swing_factor * physics.floppiness * mass * horizontal;
    for (std::size_t i = 0; i < kCupCount; ++i) {
      Cup& cup = cups_[i];
      if (!cup.gripping) continue;
      const double load = (vertical + swing) / holding;
      if (load > hold_n(cup) && cup.valve) {
        fail_cup(i, "load " + std::to_string(static_cast<int>(load)) + " N over holding " +
                        std::to_string(static_cast<int>(hold_n(cup))) + " N at " +
                        std::to_string(static_cast<int>(cup.vacuum_pa / 1000)) + " kPa");
      }
    }
    payload_kg_ = vertical / kGravity;
  }
}

void SimWorld::settle_pick() {
  int holding = 0;
  for (const Cup& cup : cups_) holding += cup.gripping ? 1 : 0;
  if (state_ == PieceState::kResting || holding > 0) return;
  // Nothing holds the piece any more: it is on the belt, back in the box, or on the floor.
  const double x = X_base_tool_.translation().x();
  const bool over_belt = x >= config_.belt_min_x_m;
  const bool released =
      std::none_of(cups_.begin(), cups_.end(), [](const Cup& c) { return c.valve; });
  if (over_belt && released) {
    if (truth_.outcome == GroundTruth::Outcome::kNone)
      record(GroundTruth::Outcome::kS, -1, "placed on the belt");
    stack_.pop_back();
    if (lower_piece_attached_ && !stack_.empty()) stack_.pop_back();
  } else if (lift_done_ && !over_belt) {
    stack_.pop_back();  // fell outside the box on the way
  } else {
    // Fell back into the box: it lands anew, with new folds.
    const double base_z = stack_.back().X_base_piece.translation().z();
    stack_.back() = make_piece(pieces_made_++, base_z);
  }
  state_ = PieceState::kResting;
  lower_piece_attached_ = false;
  lift_done_ = false;
  payload_kg_ = 0.0;
  pick_open_ = truth_.outcome == GroundTruth::Outcome::kNone && pick_open_;
  if (stack_.empty()) refill_box();
}

void SimWorld::step() {
  const double dt = sample_period_s();
  t_s_ += dt;
  const GripperSpec& g = config_.gripper;
  const auto centers = g.cup_centers_tool();

  for (std::size_t i = 0; i < kCupCount; ++i) {
    Cup& cup = cups_[i];
    const Vec3 rim_center = X_base_tool_ * Vec3(centers[i].x(), centers[i].y(), 0.0);
    if (!stack_.empty() && (state_ != PieceState::kCarried) && cup.rise_m <= 0.0 && !cup.lost) {
      update_contact(i, rim_center);
    }
    update_vacuum(i);
    const bool in_contact = cup.contact_force_n > 0.0;
    if (!cup.gripping && !cup.lost && cup.valve && in_contact && state_ == PieceState::kResting &&
        cup.vacuum_pa >= config_.hardware.grip_vacuum_pa) {
      cup.gripping = true;
      cup.ever_gripped = true;
      cup.rim_z_at_grip = rim_center.z();
      cup.compression_at_grip = cup.compression_m;
    }
    if (cup.gripping && !cup.valve && cup.vacuum_pa < config_.hardware.grip_vacuum_pa) {
      cup.gripping = false;  // released on purpose
    }
    if (cup.gripping) {
      // The pistons and bellows relax before the cup starts to pull the meat up.
      const double rise =
          std::max(0.0, rim_center.z() - cup.rim_z_at_grip - cup.compression_at_grip);
      cup.rise_speed_m_per_s = std::max(0.0, (rise - cup.rise_m) / dt);
      cup.rise_m = rise;
    }
  }
  // A gripping cup that gives way to the load ends its grip.
  int holding = 0;
  double rise_sum = 0.0;
  for (const Cup& cup : cups_) {
    holding += cup.gripping ? 1 : 0;
    rise_sum += cup.gripping ? cup.rise_m : 0.0;
  }
  if (state_ == PieceState::kResting && holding > 0 && rise_sum > 0.0) {
    state_ = PieceState::kPeeling;
    grasp_squeeze_n_ = 0.0;
    for (std::size_t i = 0; i < kCupCount; ++i) {
      grasp_squeeze_n_ += cups_[i].contact_force_n;
      if (!cups_[i].ever_gripped) {
        record(GroundTruth::Outcome::kFL, static_cast<int>(i),
               "cup " + std::to_string(i) + " never sealed: leak " +
                   std::to_string(static_cast<int>(cups_[i].leak_m2 * 1e6)) + " mm2, ridges " +
                   mm(cups_[i].worst_excess_m) + " beyond what the lip follows");
      }
    }
  }
  if (holding > 0) carried_rise_m_ = rise_sum / holding;
  // The lift is done once the piece hangs free this high; it stays done.
  if (state_ == PieceState::kCarried && carried_rise_m_ >= config_.hardware.lift_complete_m)
    lift_done_ = true;
  // No cup ever sealed, and the tool has left the piece: the vacuum was never made.
  bool any_contact = false;
  bool any_valve = false;
  for (const Cup& cup : cups_) {
    any_contact = any_contact || cup.contact_force_n > 0.0;
    any_valve = any_valve || cup.valve;
  }
  if (state_ == PieceState::kResting && any_valve && any_contact) touched_with_vacuum_ = true;
  if (state_ == PieceState::kResting && touched_with_vacuum_ && !any_contact && holding == 0 &&
      pick_open_) {
    int worst = 0;
    for (std::size_t i = 1; i < kCupCount; ++i) {
      if (cups_[i].leak_m2 > cups_[static_cast<std::size_t>(worst)].leak_m2)
        worst = static_cast<int>(i);
    }
    const Cup& w = cups_[static_cast<std::size_t>(worst)];
    record(GroundTruth::Outcome::kFL, worst,
           "no cup sealed; cup " + std::to_string(worst) + " leaked " +
               std::to_string(static_cast<int>(w.leak_m2 * 1e6)) + " mm2 over ridges " +
               mm(w.worst_excess_m) + " beyond what the lip follows");
    pick_open_ = false;
    touched_with_vacuum_ = false;
    const double base_z = stack_.back().X_base_piece.translation().z();
    stack_.back() = make_piece(pieces_made_++, base_z);  // the failed attempt disturbs the piece
  }
  update_loads();
  settle_pick();

  // Sensors at the sample rate.
  const bool dropout =
      t_s_ >= faults_.sensor_dropout_from_s && t_s_ < faults_.sensor_dropout_until_s;
  if (!dropout) {
    for (std::size_t i = 0; i < kCupCount; ++i) {
      const double noisy =
          cups_[i].vacuum_pa + config_.hardware.sensor_noise_pa * unit_noise_(rng_);
      samples_.push_back(
          {t_s_, static_cast<std::uint8_t>(i), static_cast<float>(std::max(0.0, noisy))});
      if (live_tap_) live_tap_->push(samples_.back());
    }
  }
  payload_samples_.push_back(
      {t_s_, static_cast<float>(std::max(
                 0.0, payload_kg_ + config_.hardware.payload_noise_kg * unit_noise_(rng_)))});
}

void SimWorld::drain_samples(std::vector<VacuumSample>& out) {
  out.insert(out.end(), samples_.begin(), samples_.end());
  samples_.clear();
}

void SimWorld::drain_payload(std::vector<PayloadSample>& out) {
  out.insert(out.end(), payload_samples_.begin(), payload_samples_.end());
  payload_samples_.clear();
}

double SimWorld::payload_kg() const { return payload_kg_; }

CameraFrame SimWorld::capture() {
  CameraFrame frame;
  frame.t_s = t_s_;
  if (faults_.camera_timeout_next) {
    faults_.camera_timeout_next = false;
    frame.status = PortStatus::kTimeout;
    return frame;
  }
  if (stack_.empty()) refill_box();
  // A new pick: the cups start free, the verdict open.
  for (Cup& cup : cups_) cup = Cup{};
  state_ = PieceState::kResting;
  lower_piece_attached_ = false;
  carried_rise_m_ = 0.0;
  truth_ = GroundTruth{};
  pick_open_ = true;
  touched_with_vacuum_ = false;
  lift_done_ = false;

  const Piece& top = stack_.back();
  frame.cloud_base = sample_piece_surface(top.shape, top.X_base_piece, config_.camera, rng_);
  // A small top-down depth image over the box for the console (camera 1.5 m up).
  constexpr int kCols = 160;
  constexpr int kRows = 120;
  constexpr double kCameraHeight_m = 1.5;
  constexpr double kPixel_m = 0.005;
  frame.depth_m =
      cv::Mat(kRows, kCols, CV_32F, cv::Scalar(std::numeric_limits<float>::quiet_NaN()));
  frame.rgb = cv::Mat(kRows, kCols, CV_8UC3, cv::Scalar(40, 40, 40));
  for (const auto& p : frame.cloud_base) {
    const int c = static_cast<int>((p.x() - config_.box_center_m.x()) / kPixel_m) + kCols / 2;
    const int r = static_cast<int>((p.y() - config_.box_center_m.y()) / kPixel_m) + kRows / 2;
    if (c < 0 || r < 0 || c >= kCols || r >= kRows) continue;
    frame.depth_m.at<float>(r, c) = static_cast<float>(kCameraHeight_m - p.z());
    const auto shade = static_cast<unsigned char>(
        std::clamp(120.0 + 2000.0 * (p.z() - top.X_base_piece.translation().z()), 0.0, 255.0));
    frame.rgb.at<cv::Vec3b>(r, c) = cv::Vec3b(static_cast<unsigned char>(shade * 0.7),
                                              static_cast<unsigned char>(shade * 0.7), shade);
  }
  return frame;
}

}  // namespace pickcell::sim

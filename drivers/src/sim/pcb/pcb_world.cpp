#include "pickcell/drivers/sim/pcb/pcb_world.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <opencv2/imgproc.hpp>

#include "pickcell/drivers/sim/gravity.hpp"

namespace pickcell::sim::pcb {

namespace {
constexpr int kImageWidth = 640;
constexpr int kImageHeight = 480;
constexpr double kHangingTiltRad = 0.3;
/// Points round the lip that decide which board it lies on.
constexpr int kLipProbes = 32;
/// The top board's edge in the image: wide enough that the segmentation's
/// opening keeps the gap.
constexpr int kEdgeLinePx = 3;

/// Whether a point (first board's frame) lies on the second board.
bool on_second(const RestingBoard& second, const Vec2& xy_m) {
  return second.board.height_at(second.on_first.to_board(xy_m)) > 0.0;
}
}  // namespace

PcbWorld::PcbWorld(const PcbSceneConfig& config, PcbBoard board, const BoardPose& pose,
                   std::uint64_t seed)
    : config_(config),
      board_(std::move(board)),
      pose_(pose),
      rng_(seed),
      trace_rng_(seed ^ 0x9E3779B97F4A7C15ull),
      payload_rng_(seed ^ 0xC2B2AE3D27D4EB4Full) {
  if (config_.camera_error_m > 0.0) {
    std::normal_distribution<double> n(0.0, config_.camera_error_m);
    camera_offset_m_ = Vec2(n(rng_), n(rng_));
  } else {
    camera_offset_m_ = Vec2::Zero();
  }
  if (config_.surface_height_error_m > 0.0)
    surface_drop_m_ = std::normal_distribution<double>(0.0, config_.surface_height_error_m)(rng_);
}

void PcbWorld::advance(double dt_s) {
  t_s_ += dt_s;
  belt_travel_m_ += config_.belt_velocity.norm() * dt_s;
  if (!lifted_) pose_.xy_m += config_.belt_velocity * dt_s;
}

std::int64_t PcbWorld::encoder_count() const {
  const double per_pulse =
      std::numbers::pi * config_.encoder_roller_diameter_m / config_.encoder_pulses_per_rev;
  return static_cast<std::int64_t>(std::floor(belt_travel_m_ / per_pulse));
}

std::array<double, 4> PcbWorld::noisy(const std::array<double, 4>& p) {
  if (!(config_.sensor_noise_pa > 0.0)) return p;
  std::normal_distribution<double> n(0.0, config_.sensor_noise_pa);
  return {p[0] + n(rng_), p[1] + n(rng_), p[2] + n(rng_), p[3] + n(rng_)};
}

std::array<double, 4> PcbWorld::press(const Vec2& cup_xy_m, double cup_yaw_rad, double lip_height_m,
                                      double duration_s, const Vec2& cup_velocity) {
  // A board still hanging from the cup (it held, but not enough for the cell)
  // came along with it, and is put down where the cup now comes down.
  if (lifted_ && gripped_second_) {
    // The second board alone hung from the cup: it comes down where the
    // cup does, still (at least partly) on the first.
    const double c = std::cos(pose_.yaw_rad), s = std::sin(pose_.yaw_rad);
    const Vec2 d = cup_xy_m - last_cup_xy_m_;
    second_->on_first.xy_m += Vec2(c * d.x() + s * d.y(), -s * d.x() + c * d.y());
    compose();
  } else if (lifted_) {
    pose_.xy_m += cup_xy_m - last_cup_xy_m_;
  }
  lifted_ = false;
  gripped_second_ = false;
  second_up_ = false;
  hanging_kg_ = 0.0;
  const int samples =
      std::max(1, static_cast<int>(std::lround(duration_s * config_.sensor_rate_hz)));
  const double dt = duration_s / samples;
  const bool still = (config_.belt_velocity - cup_velocity).norm() < 1e-9;
  Vec2 cup = cup_xy_m;
  std::array<double, 4> sum{};
  ChamberSeal seal;
  for (int k = 0; k < samples; ++k) {
    cup_board_xy_ = pose_.to_board(cup);
    // Nothing moves relative to the cup: one evaluation serves the pause.
    if (k == 0 || !still)
      seal = seal_chambers(surface(), cup_board_xy_, cup_yaw_rad - pose_.yaw_rad,
                           lip_height_m + surface_drop_m_, config_.cup);
    const std::array<double, 4> r = noisy(seal.vacuum_pa);
    for (int i = 0; i < 4; ++i) sum[i] += r[i] / samples;
    pose_ = drag_step(pose_, board_, seal, cup, cup_velocity, config_.belt_velocity, dt,
                      config_.drag, config_.cup);
    cup += cup_velocity * dt;
    t_s_ += dt;
    belt_travel_m_ += config_.belt_velocity.norm() * dt;
    if (tap_) tap_(t_s_, r);
  }
  cup_board_xy_ = pose_.to_board(cup);
  cup_down_ = true;
  last_cup_xy_m_ = cup;
  last_yaw_board_rad_ = cup_yaw_rad - pose_.yaw_rad;
  last_seal_ = seal;
  return sum;
}

std::array<double, 4> PcbWorld::lift(double duration_s) {
  cup_down_ = false;
  // Which board the lip lies on: wholly on the second board, it lifts that
  // one alone; anywhere else it lifts the first (and pulls the second along
  // with it where the lip is partly on it).
  bool lip_on_second = false, lip_on_first_only = false;
  if (second_) {
    for (int i = 0; i < kLipProbes; ++i) {
      const double a = 2.0 * std::numbers::pi * i / kLipProbes;
      const Vec2 p = cup_board_xy_ + config_.cup.lip_radius_m * Vec2(std::cos(a), std::sin(a));
      if (on_second(*second_, p))
        lip_on_second = true;
      else if (board_.height_at(p) > 0.0)
        lip_on_first_only = true;
    }
  }
  gripped_second_ = lip_on_second && !lip_on_first_only;
  const PcbBoard& held_board = gripped_second_ ? second_->board : surface();
  const Vec2 cup_xy = gripped_second_ ? second_->on_first.to_board(cup_board_xy_) : cup_board_xy_;
  const double cup_yaw =
      gripped_second_ ? last_yaw_board_rad_ - second_->on_first.yaw_rad : last_yaw_board_rad_;

  // Off the station the cup's push is gone: the board hangs free to tilt
  // onto the lip, and the lip keeps the compression the suction alone gives.
  // A good seal pulls the board tight; a partial one opens up further.
  if (last_seal_.touching) {
    const double pull = suction_force_n(last_seal_.vacuum_pa, config_.cup);
    const double kept =
        config_.cup.lip_compliance_m * std::min(1.0, pull / config_.cup.lip_full_compression_n);
    const ChamberSeal free_tilt =
        seal_chambers(held_board, cup_xy, cup_yaw, -1.0, config_.cup, kHangingTiltRad);
    last_seal_ = seal_chambers(held_board, cup_xy, cup_yaw, free_tilt.highest_m - kept, config_.cup,
                               kHangingTiltRad);
  }
  const double hold = suction_force_n(last_seal_.vacuum_pa, config_.cup);

  // What would hang: the gripped board, and the second one if it comes along.
  if (gripped_second_) {
    hanging_kg_ = second_->board.mass_kg;
    hanging_lever_m_ = (second_->board.centroid_m() - cup_xy).norm();
    second_up_ = false;
  } else {
    hanging_kg_ = board_.mass_kg;
    hanging_lever_m_ = (board_.centroid_m() - cup_board_xy_).norm();
    second_up_ = false;
    if (second_) {
      // A loose board on the lifted one stays on it while its centre of mass
      // is over the lifted board and the slope it sits on stays inside its
      // friction angle. The lifted board hangs tilted by what its moment
      // squeezes out of the lip (the lift's vertical acceleration presses the
      // loose board down as much as it pulls it along, so it changes nothing).
      const Vec2 second_com = second_->on_first.to_base(second_->board.centroid_m());
      const double moment = board_.mass_kg * kGravity_m_per_s2 * hanging_lever_m_;
      const double resisted = std::max(hold, 1e-9) * config_.cup.lip_radius_m;
      const double tilt_rad = std::atan(config_.cup.lip_compliance_m / config_.cup.lip_radius_m) *
                              std::min(1.0, moment / resisted);
      const bool rests = contains(board_.outline_m, second_com) &&
                         std::tan(tilt_rad) < config_.board_on_board_friction;
      second_up_ = lip_on_second || rests;
      if (second_up_) {
        const double m2 = second_->board.mass_kg;
        const Vec2 com =
            (board_.mass_kg * board_.centroid_m() + m2 * second_com) / (board_.mass_kg + m2);
        hanging_kg_ += m2;
        hanging_lever_m_ = (com - cup_board_xy_).norm();
      }
    }
  }
  lifted_ = last_seal_.touching && hold > hold_needed_n(config_.lift_acceleration_m_per_s2);
  if (!lifted_) {
    gripped_second_ = false;
    second_up_ = false;
    hanging_kg_ = 0.0;
  }
  boards_lifted_ = lifted_ ? (second_up_ ? 2 : 1) : 0;
  // The robot follows the belt while lifting: the cup's place moves with it.
  last_cup_xy_m_ += config_.belt_velocity * duration_s;
  // The cup rides with the board while it lifts (the robot tracks the belt),
  // so a board left behind moves on under it.
  t_s_ += duration_s;
  belt_travel_m_ += config_.belt_velocity.norm() * duration_s;
  if (!lifted_ || gripped_second_) pose_.xy_m += config_.belt_velocity * duration_s;
  const std::array<double, 4> reading =
      noisy(lifted_ ? last_seal_.vacuum_pa : open_cup_vacuum(config_.cup));
  if (tap_) {
    // The sensors sample on the way up; the last sample is the reading.
    const int samples =
        std::max(1, static_cast<int>(std::lround(duration_s * config_.sensor_rate_hz)));
    const double t0 = t_s_ - duration_s;
    for (int k = 1; k < samples; ++k) tap_(t0 + duration_s * k / samples, traced(held_or_open()));
    tap_(t_s_, reading);
  }
  // The arm's next move: a loose board riding along slides off when the
  // move's acceleration beats its friction (it falls clear of the station).
  if (second_up_ && config_.next_move_acceleration_m_per_s2 >
                        config_.board_on_board_friction * kGravity_m_per_s2) {
    second_.reset();
    second_up_ = false;
    hanging_kg_ = board_.mass_kg;
    hanging_lever_m_ = (board_.centroid_m() - cup_board_xy_).norm();
  }
  // A hold that only just lifted the board does not survive the jerk of the
  // arm's next move: the board drops back where it was.
  if (lifted_ && !transport_holds(config_.next_move_acceleration_m_per_s2)) {
    lifted_ = false;
    gripped_second_ = false;
    second_up_ = false;
    hanging_kg_ = 0.0;
  }
  return reading;
}

double PcbWorld::hold_needed_n(double acceleration_m_per_s2) const {
  return hanging_kg_ * (kGravity_m_per_s2 + acceleration_m_per_s2) *
         (1.0 + config_.peel_factor * hanging_lever_m_ / config_.cup.lip_radius_m);
}

bool PcbWorld::transport_holds(double acceleration_m_per_s2) const {
  return suction_force_n(last_seal_.vacuum_pa, config_.cup) > hold_needed_n(acceleration_m_per_s2);
}

double PcbWorld::hanging_mass_kg() const { return lifted_ ? hanging_kg_ : 0.0; }

double PcbWorld::payload_kg() {
  const double kg = hanging_mass_kg();
  if (!(config_.payload_noise_kg > 0.0)) return kg;
  return kg + std::normal_distribution<double>(0.0, config_.payload_noise_kg)(payload_rng_);
}

void PcbWorld::lay_second_board(RestingBoard second) {
  second_ = std::move(second);
  compose();
}

void PcbWorld::compose() {
  if (!second_) return;
  const PcbBoard& a = board_;
  const PcbBoard& b = second_->board;
  const BoardPose& on = second_->on_first;
  // The raster covers both boards, in the first board's frame.
  auto corners = [](const PcbBoard& board) {
    const Vec2 lo = board.raster_origin_m;
    const Vec2 hi = lo + board.cell_m * Vec2(board.height_m.cols - 1, board.height_m.rows - 1);
    return std::array<Vec2, 4>{lo, Vec2(hi.x(), lo.y()), hi, Vec2(lo.x(), hi.y())};
  };
  Vec2 lo = a.raster_origin_m, hi = lo;
  for (const Vec2& c : corners(a)) {
    lo = lo.cwiseMin(c);
    hi = hi.cwiseMax(c);
  }
  for (const Vec2& c : corners(b)) {
    lo = lo.cwiseMin(on.to_base(c));
    hi = hi.cwiseMax(on.to_base(c));
  }
  // It rests on the first board's highest point under it.
  double base_m = 0.0;
  for (int row = 0; row < b.height_m.rows; row += 4)
    for (int col = 0; col < b.height_m.cols; col += 4)
      if (b.height_m.at<float>(row, col) > 0.0f)
        base_m = std::max(base_m,
                          a.height_at(on.to_base(b.raster_origin_m + b.cell_m * Vec2(col, row))));
  PcbBoard& s = surface_;
  s = PcbBoard{};
  s.level = a.level;
  s.outline_m = a.outline_m;
  s.thickness_m = a.thickness_m;
  s.mass_kg = a.mass_kg;
  s.cell_m = a.cell_m;
  s.raster_origin_m = lo;
  const int cols = static_cast<int>(std::ceil((hi.x() - lo.x()) / s.cell_m)) + 1;
  const int rows = static_cast<int>(std::ceil((hi.y() - lo.y()) / s.cell_m)) + 1;
  s.height_m = cv::Mat::zeros(rows, cols, CV_32F);
  for (int row = 0; row < rows; ++row) {
    float* h = s.height_m.ptr<float>(row);
    for (int col = 0; col < cols; ++col) {
      const Vec2 p = lo + s.cell_m * Vec2(col, row);
      const double hb = b.height_at(on.to_board(p));
      h[col] =
          static_cast<float>(hb > 0.0 ? std::max(a.height_at(p), base_m + hb) : a.height_at(p));
    }
  }
  // The first board's holes under the second are covered; the second's open
  // onto the gap between them, which is open at the edges.
  for (const Via& v : a.vias)
    if (!on_second(*second_, v.xy_m)) s.vias.push_back(v);
  for (const Via& v : b.vias) s.vias.push_back({on.to_base(v.xy_m), v.radius_m});
  s.parts = a.parts;
}

bool PcbWorld::transport() {
  return lifted_ && transport_holds(config_.transport_acceleration_m_per_s2);
}

bool PcbWorld::carry(double duration_s, double accelerate_s) {
  const bool holds = transport();
  // A board let go by the lift's end is gone as the move starts; one the
  // swing's acceleration tears off goes while the arm speeds up.
  const double drop_after_s = !lifted_ ? -1.0 : (holds ? duration_s + 1.0 : 0.5 * accelerate_s);
  const int samples =
      std::max(1, static_cast<int>(std::lround(duration_s * config_.sensor_rate_hz)));
  const double dt = duration_s / samples;
  for (int k = 1; k <= samples; ++k) {
    advance(dt);
    if (lifted_ && k * dt > drop_after_s) lifted_ = false;
    if (tap_) tap_(t_s_, traced(held_or_open()));
  }
  return holds;
}

void PcbWorld::release(double duration_s) {
  lifted_ = false;
  cup_down_ = false;
  hanging_kg_ = 0.0;
  advance(duration_s);
}

std::array<double, 4> PcbWorld::traced(const std::array<double, 4>& p) {
  if (!(config_.sensor_noise_pa > 0.0)) return p;
  std::normal_distribution<double> n(0.0, config_.sensor_noise_pa);
  return {p[0] + n(trace_rng_), p[1] + n(trace_rng_), p[2] + n(trace_rng_), p[3] + n(trace_rng_)};
}

std::array<double, 4> PcbWorld::held_or_open() const {
  return lifted_ ? last_seal_.vacuum_pa : open_cup_vacuum(config_.cup);
}

std::array<double, 4> PcbWorld::chamber_vacuum_now() {
  return noisy(cup_down_ || lifted_ ? last_seal_.vacuum_pa : open_cup_vacuum(config_.cup));
}

PlaneCalibration PcbWorld::calibration() const {
  const double s = config_.camera_m_per_px;
  const Vec2 c = config_.camera_centre_m;
  PlaneCalibration cal;
  cal.pixel_to_base_m =
      cv::Matx23d(s, 0, c.x() - 0.5 * kImageWidth * s, 0, s, c.y() - 0.5 * kImageHeight * s);
  return cal;
}

cv::Mat PcbWorld::render(PlaneCalibration& calibration) const {
  cv::Mat img(kImageHeight, kImageWidth, CV_8UC3, cv::Scalar(70, 70, 70));
  const double s = config_.camera_m_per_px;
  // The true camera sits off its calibrated place by the hand-eye error.
  const Vec2 true_centre = config_.camera_centre_m + camera_offset_m_;
  auto px = [&](const Vec2& base) {
    const Vec2 d = (base - true_centre) / s;
    return cv::Point(static_cast<int>(std::lround(d.x() + 0.5 * kImageWidth)),
                     static_cast<int>(std::lround(d.y() + 0.5 * kImageHeight)));
  };
  std::vector<cv::Point> outline;
  for (const Vec2& v : board_.outline_m) outline.push_back(px(pose_.to_base(v)));
  cv::fillPoly(img, std::vector<std::vector<cv::Point>>{outline}, cv::Scalar(40, 130, 30));
  for (const BoardPart& p : board_.parts) {
    std::vector<cv::Point> box;
    for (const Vec2& c : {Vec2(-1, -1), Vec2(1, -1), Vec2(1, 1), Vec2(-1, 1)})
      box.push_back(px(pose_.to_base(p.centre_m + 0.5 * c.cwiseProduct(p.size_m))));
    cv::fillConvexPoly(img, box, p.flat_top ? cv::Scalar(30, 30, 30) : cv::Scalar(120, 110, 100));
  }
  if (second_) {
    // The second board lies on top: it hides what it covers, and its edge
    // shows as a dark line where it lies over the first. That line is what
    // lets the cell's segmentation tell the two boards apart, as the paper's
    // trained detector does (the threshold takes the line for background).
    const BoardPose& on = second_->on_first;
    std::vector<cv::Point> top;
    for (const Vec2& v : second_->board.outline_m) top.push_back(px(pose_.to_base(on.to_base(v))));
    cv::fillPoly(img, std::vector<std::vector<cv::Point>>{top}, cv::Scalar(40, 130, 30));
    const auto edge = [&] {
      cv::polylines(img, std::vector<std::vector<cv::Point>>{top}, true, cv::Scalar(60, 60, 60),
                    kEdgeLinePx);
    };
    for (const BoardPart& p : second_->board.parts) {
      std::vector<cv::Point> box;
      for (const Vec2& c : {Vec2(-1, -1), Vec2(1, -1), Vec2(1, 1), Vec2(-1, 1)})
        box.push_back(px(pose_.to_base(on.to_base(p.centre_m + 0.5 * c.cwiseProduct(p.size_m)))));
      cv::fillConvexPoly(img, box, p.flat_top ? cv::Scalar(30, 30, 30) : cv::Scalar(120, 110, 100));
    }
    edge();
  }
  calibration = this->calibration();
  return img;
}

}  // namespace pickcell::sim::pcb

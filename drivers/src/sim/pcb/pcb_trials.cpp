#include "pickcell/drivers/sim/pcb/pcb_trials.hpp"

#include <numbers>
#include <random>

#include "pickcell/core/pcb/belt_tracker.hpp"
#include "pickcell/core/pcb/grasp_point.hpp"
#include "pickcell/core/pcb/regrasp_sequencer.hpp"
#include "pickcell/drivers/sim/pcb/sim_pcb_devices.hpp"

namespace pickcell::sim::pcb {

namespace {

using pickcell::pcb::BeltTracker;
using pickcell::pcb::RegraspSequencer;
using pickcell::pcb::RegraspStatus;
using pickcell::pcb::SmartCupParams;
using pickcell::pcb::Station;

const cv::Scalar kBackground(70, 70, 70);
constexpr double kSegmentThreshold = 60.0;
constexpr double kCameraPeriodS = 0.2;  // the belt camera's 5 Hz

}  // namespace

double PcbTrialStats::success_within(int jumps) const {
  int n = 0;
  for (int j = 0; j <= jumps && j < static_cast<int>(successes_by_jumps.size()); ++j)
    n += successes_by_jumps[j];
  return trials ? double(n) / trials : 0.0;
}

PcbSceneConfig scene_for(Station station) {
  PcbSceneConfig scene;
  if (station == Station::kBelt) {
    scene.belt_velocity = Vec2(0.0, 0.094);
    scene.sensor_noise_pa = 6.0;  // the belt's motor and vibration: the paper's 18 Pa floor
    scene.camera_centre_m = Vec2(0.5, -0.35);
    scene.camera_error_m = 0.003;
    scene.surface_height_error_m = 0.0008;
  }
  return scene;
}

RobotTiming timing_for(Station station) {
  RobotTiming timing;
  if (station == Station::kBelt) timing.move_overhead_s = 0.25;
  return timing;
}

PcbTrial run_pcb_trial(const SmartCupParams& params, BoardLevel level, std::uint64_t seed,
                       const PcbSceneConfig& scene, const RobotTiming& timing) {
  PcbTrial trial;
  std::mt19937_64 rng(seed * 0xD1B54A32D192ED03ull + 17);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const bool belt = scene.belt_velocity.norm() > 0.0;

  // The operator puts the board down with a random orientation.
  BoardPose pose;
  pose.yaw_rad = 2.0 * std::numbers::pi * unit(rng);
  pose.xy_m = scene.camera_centre_m + Vec2(0.03 * (unit(rng) - 0.5), 0.03 * (unit(rng) - 0.5));
  if (belt) pose.xy_m.y() -= kCameraPeriodS * scene.belt_velocity.norm() * unit(rng);
  PcbWorld world(scene, generate_board(level, seed), pose, seed ^ 0xA5A5A5A5ull);

  // Eq. 3 from the camera's image; on the belt the first detection is kept and
  // later ones of the same board skipped (one board at a time here).
  SimColorCamera camera(world);
  SimConveyor conveyor(world);
  for (Component* c : {static_cast<Component*>(&camera), static_cast<Component*>(&conveyor)}) {
    c->configure();
    c->activate();
  }
  auto count_now = [&] { return conveyor.read().encoder_count; };
  const ColorFrame frame = camera.capture();
  if (frame.status != PortStatus::kOk) return trial;
  const cv::Mat mask = pickcell::pcb::segment_board(frame.bgr, kBackground, kSegmentThreshold);
  const auto uv = pickcell::pcb::contour_mean_px(mask);
  if (!uv) return trial;
  const Vec2 xy0 = pickcell::pcb::pixel_to_base(camera.calibration(), *uv);
  const std::int64_t count0 = count_now();

  RegraspSequencer seq(params, 0.0, seed);
  const BeltTracker tracker(params);
  const double vertical_s = timing.move_overhead_s + params.lift_m / timing.vertical_speed_m_per_s;
  if (belt) {
    // Wait above the start line for the grasp point to come under the cup.
    while (tracker.carried(xy0, count0, count_now()).dot(BeltTracker::axis()) <
           params.workspace_start_m)
      world.advance(0.01);
  }
  seq.start(xy0, world.now_s(), count0);
  const Vec2 cup_velocity = params.track_belt_during_pause ? scene.belt_velocity : Vec2::Zero();
  for (;;) {
    world.advance(vertical_s);  // down ΔH, following the belt
    if (seq.beyond_workspace(count_now())) {
      trial.jumps = seq.jumps();
      return trial;
    }
    const Vec2 at = seq.approach(count_now());
    ++trial.attempts;
    pickcell::pcb::AttemptReading reading;
    const auto grasp = world.press(at, 0.0, params.grasp_height_m, params.pause_s, cup_velocity);
    trial.cup_on_board_m.push_back(world.board_pose().to_board(at));
    trial.grasp_pa.push_back(grasp);
    const auto lifted = world.lift(vertical_s);
    reading.t_s = world.now_s();
    reading.grasp_pa = grasp;
    reading.lifted_pa = lifted;
    const auto& step = seq.on_attempt(reading);
    if (step.status == RegraspStatus::kSucceeded) {
      trial.jumps = seq.jumps();
      trial.first_attempt_success = seq.jumps() == 0;
      trial.outcome = world.transport() ? TrialOutcome::kS : TrialOutcome::kFM;
      return trial;
    }
    if (step.status != RegraspStatus::kApproach) {
      trial.jumps = seq.jumps();
      return trial;
    }
    world.advance(timing.move_overhead_s + step.step_m / timing.lateral_speed_m_per_s);
  }
}

PcbTrialStats run_pcb_trials(const SmartCupParams& params, BoardLevel level, int n,
                             std::uint64_t seed, const PcbSceneConfig& scene,
                             const RobotTiming& timing) {
  PcbTrialStats stats;
  for (int i = 0; i < n; ++i) {
    const PcbTrial t =
        run_pcb_trial(params, level, seed + static_cast<std::uint64_t>(i), scene, timing);
    ++stats.trials;
    if (t.outcome == TrialOutcome::kS) {
      ++stats.successes;
      if (t.first_attempt_success) ++stats.first_attempt_successes;
      if (static_cast<int>(stats.successes_by_jumps.size()) <= t.jumps)
        stats.successes_by_jumps.resize(t.jumps + 1, 0);
      ++stats.successes_by_jumps[t.jumps];
    } else if (t.outcome == TrialOutcome::kFM) {
      ++stats.dropped;
    }
  }
  return stats;
}

PcbTrialStats run_pcb_trials(const SmartCupParams& params, BoardLevel level, int n,
                             std::uint64_t seed) {
  return run_pcb_trials(params, level, n, seed, scene_for(params.station),
                        timing_for(params.station));
}

}  // namespace pickcell::sim::pcb

#pragma once
// What one pick trial leaves behind: phase markers, the raw signals, the plan.
// Only signals a real cell has; the simulator's ground truth is kept elsewhere.

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "pickcell/core/grasp_plan.hpp"
#include "pickcell/core/point_cloud.hpp"
#include "pickcell/core/ports/robot_arm.hpp"
#include "pickcell/core/ports/vacuum_system.hpp"

namespace pickcell {

/// The phases of one trial, in order.
enum class Phase { kCapture, kPlan, kApproach, kAttach, kLift, kMove, kPlace, kRelease, kReturn };
std::string_view to_string(Phase phase);

/// When a phase ran, in cell time.
struct PhaseMarker {
  Phase phase = Phase::kCapture;
  double start_s = 0.0;
  double end_s = 0.0;
};

/// How a trial ended, as far as the cycle can tell (not the grasp outcome).
enum class TrialEnd {
  kCompleted,     ///< every phase ran
  kAborted,       ///< an abort command stopped it
  kStopped,       ///< a stop command ended it before the cups took hold
  kCameraFailed,  ///< no usable capture
  kPlanFailed,    ///< the planner rejected the cloud
  kRobotStopped,  ///< protective stop or fault
};
std::string_view to_string(TrialEnd end);

/// How many points of the capture a trial record keeps.
inline constexpr std::size_t kCloudPreviewPoints = 600;

/// The record of one trial.
struct TrialRecord {
  std::uint64_t index = 0;
  std::string recipe_name;
  Strategy strategy = Strategy::kFlat;
  double start_s = 0.0;
  double end_s = 0.0;
  std::optional<GraspPlan> plan;
  /// Up to kCloudPreviewPoints of the captured cloud (base frame), evenly
  /// strided: what the trial record keeps to draw the plan's top view.
  Points cloud_preview;
  /// Mass of the planned piece (kg): the outline's area times the thickness
  /// the captures show times the recipe's density; what the payload is
  /// compared with. 0 while the thickness is not known yet.
  double expected_mass_kg = 0.0;
  bool attach_timed_out = false;  ///< not every cup reached the hold level in time
  /// When the cycle opened the cup valves (cell time), at the grasp pose.
  std::optional<double> valves_on_s;
  std::vector<PhaseMarker> phases;
  std::vector<VacuumSample> vacuum;
  std::vector<PayloadSample> payload;
  TrialEnd end = TrialEnd::kCompleted;
  std::string message;

  double duration_s() const { return end_s - start_s; }
};

}  // namespace pickcell

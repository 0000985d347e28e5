#pragma once
// What one pick trial leaves behind: phase markers, the raw signals, the plan.
// Only signals a real cell has; the simulator's ground truth is kept elsewhere.

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "pickcell/core/cell_kind.hpp"
#include "pickcell/core/cycle/food_trial_record.hpp"
#include "pickcell/core/meat/grasp_plan.hpp"
#include "pickcell/core/pcb/smart_cup_trial.hpp"
#include "pickcell/core/point_cloud.hpp"
#include "pickcell/core/ports/robot_arm.hpp"
#include "pickcell/core/ports/vacuum_system.hpp"

namespace pickcell {

/// The phases of one trial, in order.
enum class Phase { kCapture, kPlan, kApproach, kAttach, kLift, kMove, kPlace, kRelease, kReturn };
std::string_view to_string(Phase phase);

/// When a phase ran, in cell time, and in which attempt of its trial.
struct PhaseMarker {
  Phase phase = Phase::kCapture;
  double start_s = 0.0;
  double end_s = 0.0;
  int attempt = 1;  ///< 1 for the first grasp; each regrasp counts one more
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

/// An attempt the cycle gave up after the attach (a regrasp followed): its own
/// plan, phases and signals, and why it was released.
struct AttemptRecord {
  int attempt = 1;
  Strategy strategy = Strategy::kFlat;  ///< what this attempt planned
  double start_s = 0.0;
  double end_s = 0.0;
  std::optional<GraspPlan> plan;
  std::optional<double> valves_on_s;
  std::vector<PhaseMarker> phases;
  std::vector<VacuumSample> vacuum;
  std::vector<PayloadSample> payload;
  /// Cups below the hold level when the attach time ran out (0-based), and
  /// every cup's last reading then.
  std::vector<int> failed_cups;
  std::vector<float> attach_vacuum_pa;
  std::string reason;       ///< why it was released
  std::string next_change;  ///< what the next attempt's plan changes to avoid it
};

/// The record of one trial.
struct TrialRecord {
  std::uint64_t index = 0;
  CellKind kind = CellKind::kMeat;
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
  /// The attempts released before the final one, oldest first. Everything
  /// above (plan, phases, signals, the end) is the final attempt's, so the
  /// trial's outcome is its final attempt's; `start_s` is the first's.
  std::vector<AttemptRecord> released_attempts;
  /// A smart-cup trial's attempts and chamber traces (kind kPcb); the meat
  /// fields above then hold only the phases, the times and the end.
  std::optional<pcb::SmartCupTrial> smart_cup;
  /// A food trial's product, vectors and grasp (kind kFood); the meat fields
  /// above then hold only the phases, the times and the end.
  std::optional<FoodTrialRecord> food;

  double duration_s() const { return end_s - start_s; }
  int attempts() const { return static_cast<int>(released_attempts.size()) + 1; }
};

}  // namespace pickcell

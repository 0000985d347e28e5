#include "pickcell/core/cycle/trial_record.hpp"

namespace pickcell {

std::string_view to_string(Phase phase) {
  switch (phase) {
    case Phase::kCapture:
      return "capture";
    case Phase::kPlan:
      return "plan";
    case Phase::kApproach:
      return "approach";
    case Phase::kAttach:
      return "attach";
    case Phase::kLift:
      return "lift";
    case Phase::kMove:
      return "move";
    case Phase::kPlace:
      return "place";
    case Phase::kRelease:
      return "release";
    case Phase::kReturn:
      return "return";
  }
  return "capture";
}

std::string_view to_string(TrialEnd end) {
  switch (end) {
    case TrialEnd::kCompleted:
      return "completed";
    case TrialEnd::kAborted:
      return "aborted";
    case TrialEnd::kStopped:
      return "stopped";
    case TrialEnd::kCameraFailed:
      return "camera_failed";
    case TrialEnd::kPlanFailed:
      return "plan_failed";
    case TrialEnd::kRobotStopped:
      return "robot_stopped";
  }
  return "completed";
}

}  // namespace pickcell

#include "pickcell/core/cycle/packml_state.hpp"

namespace pickcell {

std::string_view to_string(PackmlState state) {
  switch (state) {
    case PackmlState::kIdle:
      return "Idle";
    case PackmlState::kStarting:
      return "Starting";
    case PackmlState::kExecute:
      return "Execute";
    case PackmlState::kHolding:
      return "Holding";
    case PackmlState::kHeld:
      return "Held";
    case PackmlState::kCompleting:
      return "Completing";
    case PackmlState::kComplete:
      return "Complete";
    case PackmlState::kStopping:
      return "Stopping";
    case PackmlState::kStopped:
      return "Stopped";
    case PackmlState::kAborting:
      return "Aborting";
    case PackmlState::kAborted:
      return "Aborted";
    case PackmlState::kResetting:
      return "Resetting";
  }
  return "Idle";
}

std::string_view to_string(PackmlCommand command) {
  switch (command) {
    case PackmlCommand::kStart:
      return "start";
    case PackmlCommand::kHold:
      return "hold";
    case PackmlCommand::kResume:
      return "resume";
    case PackmlCommand::kStop:
      return "stop";
    case PackmlCommand::kAbort:
      return "abort";
    case PackmlCommand::kReset:
      return "reset";
  }
  return "start";
}

std::optional<PackmlState> packml_transition(PackmlState state, PackmlCommand command) {
  using S = PackmlState;
  switch (command) {
    case PackmlCommand::kStart:
      if (state == S::kIdle || state == S::kComplete) return S::kStarting;
      return std::nullopt;
    case PackmlCommand::kHold:
      if (state == S::kExecute) return S::kHolding;
      return std::nullopt;
    case PackmlCommand::kResume:
      if (state == S::kHeld || state == S::kHolding) return S::kExecute;
      return std::nullopt;
    case PackmlCommand::kStop:
      switch (state) {
        case S::kIdle:
        case S::kStarting:
        case S::kExecute:
        case S::kHolding:
        case S::kHeld:
        case S::kComplete:
        case S::kCompleting:
          return S::kStopping;
        default:
          return std::nullopt;
      }
    case PackmlCommand::kAbort:
      if (state == S::kAborting || state == S::kAborted) return std::nullopt;
      return S::kAborting;
    case PackmlCommand::kReset:
      if (state == S::kStopped || state == S::kComplete || state == S::kAborted)
        return S::kResetting;
      return std::nullopt;
  }
  return std::nullopt;
}

PackmlState packml_settled(PackmlState state) {
  switch (state) {
    case PackmlState::kStarting:
      return PackmlState::kExecute;
    case PackmlState::kHolding:
      return PackmlState::kHeld;
    case PackmlState::kCompleting:
      return PackmlState::kComplete;
    case PackmlState::kStopping:
      return PackmlState::kStopped;
    case PackmlState::kAborting:
      return PackmlState::kAborted;
    case PackmlState::kResetting:
      return PackmlState::kIdle;
    default:
      return state;
  }
}

bool packml_cycle_active(PackmlState state) {
  switch (state) {
    case PackmlState::kStarting:
    case PackmlState::kExecute:
    case PackmlState::kHolding:
    case PackmlState::kHeld:
    case PackmlState::kCompleting:
    case PackmlState::kStopping:
    case PackmlState::kAborting:
      return true;
    default:
      return false;
  }
}

}  // namespace pickcell

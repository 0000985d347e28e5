#pragma once
// The cell's state in PackML terms (ISA-TR88.00.02), as the console and the
// MES see it. Acting states (Starting, Holding, ...) last while the cell does
// what the command asked; the runtime settles them when that is done.
//
//   Idle --start--> Starting -> Execute --(all trials)--> Completing -> Complete
//   Execute --hold--> Holding -> Held --resume--> Execute
//   {Idle, Starting, Execute, Holding, Held, Complete} --stop--> Stopping -> Stopped
//   any but Aborting/Aborted --abort--> Aborting -> Aborted
//   {Stopped, Complete, Aborted} --reset--> Resetting -> Idle
//
// Two simplifications, both documented for operators: a start is accepted in
// Complete as well as Idle (the cell is in a known state after a completed
// cycle), and reset leaves Aborted directly (PackML's Clearing is folded in,
// since the hardware emergency stop is reset on the cell, not here).

#include <optional>
#include <string_view>

namespace pickcell {

enum class PackmlState {
  kIdle,
  kStarting,
  kExecute,
  kHolding,
  kHeld,
  kCompleting,
  kComplete,
  kStopping,
  kStopped,
  kAborting,
  kAborted,
  kResetting,
};
std::string_view to_string(PackmlState state);

/// Commands an operator or the MES can give.
enum class PackmlCommand { kStart, kHold, kResume, kStop, kAbort, kReset };
std::string_view to_string(PackmlCommand command);

/// The acting state a command leads to from `state`, or nothing if the command
/// is not allowed there.
std::optional<PackmlState> packml_transition(PackmlState state, PackmlCommand command);

/// The state an acting state settles into once its action is done (Starting →
/// Execute, Holding → Held, ...); a waiting state settles into itself.
PackmlState packml_settled(PackmlState state);

/// True for the states in which a cycle is under way (its trials may run).
bool packml_cycle_active(PackmlState state);

}  // namespace pickcell

#pragma once
// What the cell runtime tells the rest of the server: the trials' start times,
// the alarms, the counters for /metrics, what /health reports, and the running
// cycle's progress. Plain values, copied out under the runtime's lock.

#include <chrono>
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "pickcell/core/cycle/packml_state.hpp"

namespace pickcell::server {

/// A trial and the cell time it began at.
struct TrialStart {
  std::uint64_t trial = 0;
  double start_s = 0.0;
};

/// The trial of `starts` (oldest first) running at cell time `t_s`; the oldest
/// one for an earlier time, and 0 when there are none.
std::uint64_t trial_at(const std::vector<TrialStart>& starts, double t_s);

/// An active alarm, until a reset acknowledges it.
struct Alarm {
  std::int64_t id = 0;
  std::string severity;  ///< "warning" or "error"
  /// "protective_stop", "emergency_stop", "safeguard_stop", "no_piece",
  /// "db_write", "cycle_failed"
  std::string code;
  std::string message;
  std::string since_utc;
};

/// Counters for /metrics, read without stopping the cell.
struct CellCounters {
  std::map<std::string, long> trials_by_outcome;
  long trials = 0;
  double trial_seconds_sum = 0.0;  ///< cell time
  std::size_t writer_samples_dropped = 0;
  std::size_t writer_errors = 0;
};

/// What /health reports about the cell, read under one short lock.
struct CellHealth {
  PackmlState state = PackmlState::kIdle;
  std::vector<Alarm> alarms;                  ///< active (not yet reset)
  std::vector<std::string> devices_in_error;  ///< "robot", "vacuum", "camera"
  bool trial_write_failed = false;            ///< the latest trial could not be stored
  /// Since the stream pump's timer last called poll() (which raises the
  /// database alarms); empty before the first call.
  std::optional<double> since_poll_s;
};

/// The running or last cycle, as GET /cell shows it.
struct CycleProgress {
  std::int64_t id = 0;
  std::int64_t recipe_id = 0;
  std::string recipe;
  int requested = 0;
  int done = 0;
  std::uint64_t trial = 0;
  std::string phase;
  std::string end;  ///< empty while it runs
};

}  // namespace pickcell::server

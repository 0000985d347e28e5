#pragma once
// The cycle thread: it takes the queued cycle, has the trial source run it,
// and hands what the cycle reports on without waiting (the trial writer, the
// stream's events, the progress GET /cell shows). Only this thread touches
// the devices: between cycles it wakes every kSupervisePeriod to bring them
// up and recover them (DeviceSupervisor) and to raise the robot's safety
// stops as alarms (SafetyWatch), which it also checks at every phase of a
// cycle. Its state is guarded by the PackML controller's lock.

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <thread>

#include "pickcell/core/recipe.hpp"
#include "pickcell/db/trial_writer.hpp"
#include "pickcell/server/cell/cell_status.hpp"
#include "pickcell/server/cell/device_supervisor.hpp"
#include "pickcell/server/cell/latency_summary.hpp"
#include "pickcell/server/cell/packml_controller.hpp"
#include "pickcell/server/cell/safety_watch.hpp"
#include "pickcell/server/cell/trial_source.hpp"

namespace pickcell::server {

/// What the cycle thread publishes for the handlers, under the controller's lock.
struct CellProgress {
  CycleProgress cycle;
  std::deque<TrialStart> trial_starts;  ///< the latest few, oldest first
  nlohmann::json last_trial;
  nlohmann::json drivers = nlohmann::json::array();  ///< as the source last listed them
  CellCounters counters;
};

/// A cycle the database has, waiting for the cycle thread.
struct CycleJob {
  std::int64_t cycle_id = 0;
  Recipe recipe;
  int trials = 0;
};

/// The cycle thread's name (Linux allows 15 characters).
inline constexpr const char* kCycleThreadName = "pickcell-cycle";
/// How often the idle cycle thread looks after the devices.
inline constexpr std::chrono::milliseconds kSupervisePeriod{20};

class CycleWorker final : public CycleControl {
 public:
  /// Starts the thread; the source is warmed up on it before the first cycle.
  CycleWorker(PackmlController& packml, db::TrialWriter& writer, BoundedQueue<StreamEvent>& events,
              CellProgress& progress, LatencySummary& plan_latency,
              std::unique_ptr<TrialSource> source);
  /// Ends the thread after the running cycle (shutdown_cycle() ends that first).
  ~CycleWorker() override;
  CycleWorker(const CycleWorker&) = delete;
  CycleWorker& operator=(const CycleWorker&) = delete;

  // With the controller's lock held:
  /// A start was accepted: a stop or abort from now on cancels it.
  void expect_job() { cancel_job_ = false; }
  /// Queues the cycle expect_job() announced.
  void submit(CycleJob job);
  /// Whether a held cycle waits between trials.
  bool held() const { return running_ && source_->held(); }
  /// Why a cycle cannot start now (a device not active, a safety stop in
  /// force), or empty.
  std::string why_not_start() const;

  /// Ends the running cycle safely: a controlled stop, an abort after
  /// `grace_s`. Takes the lock itself.
  void shutdown_cycle(double grace_s);

  // CycleControl, with the controller's lock held.
  bool running() const override { return running_; }
  void hold() override { source_->hold(); }
  void resume() override { source_->resume(); }
  void stop() override { source_->stop(); }
  void abort() override { source_->abort(); }
  void cancel_pending() override { cancel_job_ = true; }
  std::string reset_refusal() const override;
  void on_reset() override;

 private:
  class Tee;

  void loop();
  void run_job(const CycleJob& job);
  void refresh_driver_status();  ///< holds the lock, on the cycle thread
  /// Brings the devices up, recovers them, raises safety alarms; between cycles.
  void supervise();
  /// Raises an alarm for a safety stop that began; holds the lock, on the cycle thread.
  void watch_safety();
  /// Deactivates the active devices as the thread ends.
  void deactivate_devices();

  PackmlController& packml_;
  db::TrialWriter& writer_;
  BoundedQueue<StreamEvent>& events_;
  CellProgress& progress_;
  LatencySummary& plan_latency_;
  /// How this cell kind makes trials; commands reach it while `running_`.
  std::unique_ptr<TrialSource> source_;
  std::unique_ptr<Tee> tee_;

  std::condition_variable job_ready_;
  std::condition_variable idle_;
  std::optional<CycleJob> job_;
  bool cancel_job_ = false;
  bool quit_ = false;
  bool running_ = false;  ///< source_->run() has begun and not returned
  std::uint64_t next_index_ = 0;
  DeviceSupervisor supervisor_;
  SafetyWatch safety_;  ///< current(): the stop in force as the cycle thread last saw it
  std::thread thread_;
};

}  // namespace pickcell::server

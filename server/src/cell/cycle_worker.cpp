#include "pickcell/server/cell/cycle_worker.hpp"

#include <pthread.h>
#include <spdlog/spdlog.h>

#include <chrono>

#include "pickcell/core/errors.hpp"
#include "pickcell/core/text_input.hpp"

namespace pickcell::server {

using json = nlohmann::json;

/// What the cycle reports, handed on without waiting: to the database writer,
/// to the stream's queues, and into the progress (a short lock).
class CycleWorker::Tee final : public CycleObserver {
 public:
  explicit Tee(CycleWorker& worker) : w_(worker) {}
  void on_trial_begin(std::uint64_t trial, double start_s) override {
    std::lock_guard lock(w_.packml_.mutex());
    w_.progress_.cycle.trial = trial;
    auto& starts = w_.progress_.trial_starts;
    starts.push_back({trial, start_s});
    // A stream batch spans 20 ms, far less than a trial: two starts would do.
    if (starts.size() > 4) starts.pop_front();
  }
  void on_phase(std::uint64_t trial, const PhaseMarker& marker) override {
    w_.writer_.on_phase(trial, marker);
    w_.events_.push({"phase",
                     {{"trial", trial},
                      {"phase", std::string(to_string(marker.phase))},
                      {"start_s", marker.start_s},
                      {"end_s", marker.end_s}}});
    std::lock_guard lock(w_.packml_.mutex());
    w_.progress_.cycle.phase = std::string(to_string(marker.phase));
    w_.watch_safety();
    w_.refresh_driver_status();
  }
  void on_vacuum(std::uint64_t trial, const std::vector<VacuumSample>& batch) override {
    w_.writer_.on_vacuum(trial, batch);
  }
  void on_chambers(std::uint64_t trial, const std::vector<pcb::ChamberSample>& batch) override {
    w_.writer_.on_chambers(trial, batch);
  }
  void on_trial(const TrialRecord& record) override {
    // Either kind's record: the writer classifies and stores it by its kind.
    w_.writer_.on_trial(record);
    if (record.plan) w_.plan_latency_.record(record.plan->timing.total_ms * 1e-3);
    std::lock_guard lock(w_.packml_.mutex());
    ++w_.progress_.cycle.done;
    w_.progress_.cycle.phase.clear();
  }

 private:
  CycleWorker& w_;
};

CycleWorker::CycleWorker(PackmlController& packml, db::TrialWriter& writer,
                         BoundedQueue<StreamEvent>& events, CellProgress& progress,
                         LatencySummary& plan_latency, std::unique_ptr<TrialSource> source)
    : packml_(packml),
      writer_(writer),
      events_(events),
      progress_(progress),
      plan_latency_(plan_latency),
      source_(std::move(source)),
      tee_(std::make_unique<Tee>(*this)) {
  // A held cycle waits inside run(): the safety stops are watched meanwhile.
  source_->on_idle([this] {
    std::lock_guard lock(packml_.mutex());
    watch_safety();
    refresh_driver_status();
  });
  thread_ = std::thread([this] { loop(); });
}

CycleWorker::~CycleWorker() {
  {
    std::lock_guard lock(packml_.mutex());
    quit_ = true;
  }
  job_ready_.notify_all();
  if (thread_.joinable()) thread_.join();
}

void CycleWorker::submit(CycleJob job) {
  job_ = std::move(job);
  job_ready_.notify_all();
}

void CycleWorker::on_reset() {
  // After an empty box or a protective stop, the next cycle gets a fresh
  // (refilled, re-homed) simulated cell.
  const std::string& end = progress_.cycle.end;
  if (end == "no_piece" || end == "robot_stopped") source_->renew();
}

void CycleWorker::refresh_driver_status() { progress_.drivers = source_->drivers(); }

void CycleWorker::loop() {
  // Named, so that `top -H` and tests can tell the control loop from the I/O threads.
  pthread_setname_np(pthread_self(), kCycleThreadName);
  // The planners' one-time start-up (and this thread's first-touch pages) is
  // paid here, before the first capture, not by the first trial's plan time.
  // The devices first: a real arm takes a while to connect, and GET /cell
  // shows it meanwhile.
  supervise();
  source_->warm_up();
  for (;;) {
    std::optional<CycleJob> job;
    {
      auto lock = packml_.lock();
      job_ready_.wait_for(lock, kSupervisePeriod, [&] { return quit_ || job_; });
      if (!job_ && quit_) break;
      job.swap(job_);
    }
    if (job) {
      run_job(*job);
      idle_.notify_all();
    }
    supervise();
  }
  deactivate_devices();
}

void CycleWorker::supervise() {
  const std::vector<CellDevice> devices = source_->devices();
  if (devices.empty()) return;
  // Without the lock: configuring a real device takes its time.
  supervisor_.tick(devices, DeviceSupervisor::Clock::now());
  std::lock_guard lock(packml_.mutex());
  watch_safety();
  refresh_driver_status();
}

void CycleWorker::watch_safety() {
  for (const CellDevice& device : source_->devices()) {
    if (!device.robot) continue;
    const auto alarm = safety_.observe(device.robot->safety_stop());
    if (!alarm) continue;
    packml_.raise_alarm("error", alarm->code, alarm->message);
    // Outside a cycle, a safety stop aborts the cell as it ends a cycle (the
    // move returns it): a reset, once the robot reports it clear, is Idle again.
    const PackmlState state = packml_.state();
    if (state == PackmlState::kIdle || state == PackmlState::kComplete) {
      packml_.set_state(PackmlState::kAborting);
      packml_.set_state(PackmlState::kAborted);
    }
  }
}

void CycleWorker::deactivate_devices() {
  for (const CellDevice& device : source_->devices()) {
    if (device.driver == "sim" || !device.component->active()) continue;
    try {
      device.component->deactivate();
    } catch (const std::exception& e) {
      spdlog::warn("{}: deactivate failed: {}", device.role, printable(e.what()));
    }
  }
}

std::string CycleWorker::why_not_start() const {
  if (!safety_.current().empty()) return safety_alarm(safety_.current()).message;
  const std::string active(to_string(LifecycleState::kActive));
  for (const json& device : progress_.drivers) {
    const std::string state = device.value("state", "");
    if (state == active) continue;
    std::string why =
        "the " + device.value("device", "") + " (" + device.value("driver", "") + ") is " + state;
    if (const std::string message = device.value("message", ""); !message.empty())
      why += ": " + message;
    return why + "; a cycle starts once every device is active";
  }
  return {};
}

std::string CycleWorker::reset_refusal() const {
  if (safety_.current().empty()) return {};
  return "cannot reset yet: " + safety_alarm(safety_.current()).message;
}

void CycleWorker::run_job(const CycleJob& job) {
  CycleSummary summary;
  summary.end = CycleEnd::kStopped;
  std::string failure;
  try {
    auto lock = packml_.lock();
    if (!cancel_job_) {
      // Only the cycle thread touches the devices, so the (slow) set-up for
      // the recipe runs without the lock the handlers wait on.
      lock.unlock();
      source_->prepare(job.recipe);
      lock.lock();
      refresh_driver_status();
    }
    if (cancel_job_) {
      summary.end =
          packml_.state() == PackmlState::kAborting ? CycleEnd::kAborted : CycleEnd::kStopped;
    } else {
      // Under the lock: a command given from here on reaches this cycle.
      source_->arm();
      running_ = true;
      packml_.set_state(PackmlState::kExecute);
      lock.unlock();
      summary = source_->run(job.recipe, job.trials, next_index_, *tee_);
      lock.lock();
      running_ = false;
      next_index_ = summary.next_index;
    }
  } catch (const std::exception& e) {
    // The alarm reaches clients: our own errors say what went wrong, a
    // library's text stays in the log.
    const bool ours = dynamic_cast<const Error*>(&e) != nullptr;
    if (!ours) spdlog::error("the cycle failed: {}", printable(e.what()));
    std::lock_guard lock(packml_.mutex());
    running_ = false;
    summary.end = CycleEnd::kAborted;
    failure = ours ? e.what() : "an internal error (see the server log)";
  }
  writer_.end_cycle(failure.empty() ? std::string(to_string(summary.end)) : "failed: " + failure);

  {
    std::lock_guard lock(packml_.mutex());
    progress_.cycle.end = std::string(to_string(summary.end));
    progress_.cycle.phase.clear();
    refresh_driver_status();
    if (!failure.empty())
      packml_.raise_alarm("error", "cycle_failed", "the cycle failed: " + failure);
    switch (summary.end) {
      case CycleEnd::kCompleted:
        packml_.set_state(PackmlState::kCompleting);
        break;
      case CycleEnd::kStopped:
        packml_.set_state(PackmlState::kStopping);
        break;
      case CycleEnd::kAborted:
        packml_.set_state(PackmlState::kAborting);
        break;
      case CycleEnd::kRobotStopped:
        // A safety stop the robot names has its own alarm; a fault or the
        // sim's protective stop this generic one.
        watch_safety();
        if (safety_.current().empty()) {
          packml_.raise_alarm(
              "error", "protective_stop",
              "the robot reported a protective stop or fault; clear it on the cell, then reset");
        }
        packml_.set_state(PackmlState::kAborting);
        break;
      case CycleEnd::kNoPiece:
        packml_.raise_alarm("warning", "no_piece",
                            "the camera finds no piece: refill the box, then reset");
        packml_.set_state(PackmlState::kStopping);
        break;
    }
  }
  // The cycle's final state says that its record is stored: an MES that sees
  // Complete and then fetches the cycle's trials gets every one of them. The
  // robot is done, so nothing waits on the disk but this state change.
  writer_.flush();
  std::lock_guard lock(packml_.mutex());
  packml_.set_state(packml_settled(packml_.state()));  // a stop or abort given meanwhile counts
}

void CycleWorker::shutdown_cycle(double grace_s) {
  auto lock = packml_.lock();
  const PackmlState state = packml_.state();
  if (!packml_cycle_active(state)) return;
  if (state != PackmlState::kStopping && state != PackmlState::kAborting) {
    spdlog::info("shutdown: stopping the cycle (a held piece is placed first)");
    packml_.set_state(PackmlState::kStopping);
    if (running_)
      source_->stop();
    else
      cancel_job_ = true;
  }
  const auto done = [&] { return !packml_cycle_active(packml_.state()); };
  if (!idle_.wait_for(lock, std::chrono::duration<double>(grace_s), done)) {
    spdlog::warn("shutdown: the cycle did not stop in {} s; aborting", grace_s);
    if (running_) source_->abort();
    idle_.wait(lock, done);
  }
}

}  // namespace pickcell::server

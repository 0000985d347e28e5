#pragma once
// The database writer: one thread owns the TrialStore and writes each trial in
// one transaction; the cycle hands it work through a bounded queue and never
// waits on the disk.

#include <condition_variable>
#include <cstdint>
#include <deque>
#include <filesystem>
#include <functional>
#include <future>
#include <mutex>
#include <thread>
#include <variant>
#include <vector>

#include "pickcell/core/meat/pick_cycle.hpp"
#include "pickcell/db/trial_store.hpp"

namespace pickcell::db {

/// A trial as the writer stored it: what the stream and the console show.
struct WrittenTrial {
  std::int64_t id = 0;
  std::int64_t cycle_id = 0;
  std::uint64_t index = 0;
  std::string recipe;
  Classification verdict;
  double duration_s = 0.0;
  std::string end;  ///< how the cycle saw it end (to_string(TrialEnd))
  CellKind kind = CellKind::kMeat;
  std::optional<int> jumps;  ///< a pcb trial's, when it has its smart-cup part
};

/// The verdict the writer stores: the smart-cup classifier with the recipe's
/// smart_cup params for a pcb record, the meat classifier with its signal
/// thresholds otherwise.
Classification classify_for_store(const TrialRecord& record, const Recipe& recipe);

/// A CycleObserver that logs trials to the store on its own thread.
///
/// Sample batches of a running trial (kept only so that a crash leaves partial
/// traces) are bounded: past `capacity` queued batches, new ones are dropped and
/// counted, and the cycle is never made to wait. Trial starts and completions
/// are few and always queued: a completed trial is never dropped.
class TrialWriter final : public CycleObserver {
 public:
  /// Opens the store on the writer thread; throws what TrialStore throws.
  TrialWriter(const std::filesystem::path& path, std::size_t capacity = 64,
              StoreLimits limits = {});
  ~TrialWriter() override;
  TrialWriter(const TrialWriter&) = delete;
  TrialWriter& operator=(const TrialWriter&) = delete;

  /// The cycle whose trials follow, and the recipe version they run. The future
  /// gives the cycle's id once it is written (or the write's error).
  std::future<std::int64_t> begin_cycle(const Recipe& recipe, int requested_trials);
  /// Called on the writer thread after each trial is committed; it must not
  /// block (hand the result to a queue). Set before the first cycle.
  void on_written(std::function<void(const WrittenTrial&)> callback) {
    on_written_ = std::move(callback);
  }
  void end_cycle(const std::string& reason);

  void on_phase(std::uint64_t trial, const PhaseMarker& marker) override;
  void on_vacuum(std::uint64_t trial, const std::vector<VacuumSample>& batch) override;
  void on_trial(const TrialRecord& record) override;
  /// A smart-cup trial's chamber samples as they arrive (the pcb cycle calls
  /// it; bounded and dropped like the cups' batches): what a crash leaves of
  /// its chamber trace.
  void on_chambers(std::uint64_t trial, const std::vector<pcb::ChamberSample>& batch) override;

  /// A PackML state change for the state history (OEE), written in order
  /// with the trials; few, so always queued.
  void record_state(PackmlState state, std::string at_utc);
  /// A food product rejected or missed (no trial): counted with the cycle.
  void on_food_unpicked(FoodUnpicked product);
  /// Trials stored without an MQTT outbox row because the outbox was full
  /// (StoreLimits::outbox_max_rows).
  std::int64_t outbox_refused() const;

  /// Blocks until everything queued is written (for shutdown and tests).
  void flush();
  std::size_t written() const;
  /// Sample batches dropped because the disk fell behind (partial traces only).
  std::size_t samples_dropped() const;
  /// Writes that failed (a full disk, a read-only file), and the last reason.
  std::size_t write_errors() const;
  std::string last_error() const;
  /// Whether the latest finished trial could not be written: trials are being
  /// lost now. The next trial that is written clears it.
  bool trial_write_failed() const;

 private:
  struct BeginCycle {
    Recipe recipe;
    int requested;
    std::promise<std::int64_t> id;
  };
  struct EndCycle {
    std::string reason;
  };
  struct BeginTrial {
    std::uint64_t index;
    std::string started_utc;  ///< when the cycle began it, not when it is written
  };
  struct Samples {
    std::vector<VacuumSample> samples;
  };
  struct ChamberSamples {
    std::vector<pcb::ChamberSample> samples;
  };
  struct CompleteTrial {
    TrialRecord record;
  };
  struct StateChange {
    PackmlState state;
    std::string at_utc;
  };
  using Job = std::variant<BeginCycle, EndCycle, BeginTrial, Samples, ChamberSamples, CompleteTrial,
                           StateChange, FoodUnpicked>;

  /// What the writer thread is writing into: the cycle, its recipe version,
  /// and the running trial.
  struct Cursor {
    std::int64_t cycle_id = 0;
    std::int64_t version_id = 0;
    std::int64_t trial_id = 0;
    Recipe recipe;
  };
  /// A job written: the trial for on_written_ and the counters, or the error.
  struct Written {
    bool trial_record = false;
    std::optional<WrittenTrial> trial;
    std::optional<std::string> error;
    std::int64_t outbox_refused = 0;
  };
  /// Jobs the thread took from the queue at once share a transaction.
  static constexpr std::size_t kMaxBatch = 256;

  void enqueue(Job job);
  /// Writes the jobs taken together: in one transaction, or, if any fails,
  /// each in its own.
  void write_jobs(TrialStore& store, Cursor& cursor, std::vector<Job>& jobs);
  /// Writes them in order; with `batch`, collects what each wrote and stops
  /// at the first failure (false), without it, settles each as it goes.
  bool write_in_order(TrialStore& store, Cursor& cursor, std::vector<Job>& jobs,
                      std::vector<Written>* batch);
  Written write_job(TrialStore& store, Cursor& cursor, Job& job,
                    const std::optional<std::string>& begun_utc);
  /// Once committed: on_written_ and the counters.
  void settle(const Written& written);

  const std::size_t capacity_;
  mutable std::mutex mutex_;
  std::condition_variable work_ready_;
  std::condition_variable drained_;
  std::deque<Job> jobs_;
  bool busy_ = false;
  bool stopping_ = false;
  std::size_t written_ = 0;
  std::size_t queued_samples_ = 0;
  std::size_t samples_dropped_ = 0;
  std::size_t write_errors_ = 0;
  bool trial_write_failed_ = false;
  std::int64_t outbox_refused_ = 0;
  std::string last_error_;
  StoreLimits limits_;
  std::function<void(const WrittenTrial&)> on_written_;
  std::filesystem::path path_;
  std::thread thread_;
};

}  // namespace pickcell::db

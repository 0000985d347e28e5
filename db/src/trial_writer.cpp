#include "pickcell/db/trial_writer.hpp"

#include <pthread.h>

#include <future>
#include <optional>

#include "pickcell/core/meat/trial_classifier.hpp"
#include "pickcell/core/pcb/smart_cup_classifier.hpp"
#include "pickcell/core/utc_time.hpp"

namespace pickcell::db {

namespace {

/// A food trial's outcome is the presence sensor's after the lift: held (S),
/// or the grip never made or lost in the lift (FL, as `pickcell sim` counts).
Classification classify_food_trial(const TrialRecord& record) {
  Classification verdict;
  if (record.end == TrialEnd::kAborted) {
    verdict.outcome = TrialOutcome::kAborted;
    verdict.reason = "aborted";
    return verdict;
  }
  if (record.food && record.food->presence) {
    verdict.reason = "the presence sensor saw the product after the lift";
    return verdict;
  }
  verdict.outcome = TrialOutcome::kFL;
  verdict.phase = Phase::kLift;
  verdict.reason = record.food ? "no product on the presence sensor after the lift (" +
                                     record.food->transition_end + ")"
                               : "no food record";
  return verdict;
}

}  // namespace

Classification classify_for_store(const TrialRecord& record, const Recipe& recipe) {
  if (record.kind == CellKind::kPcb) return pcb::classify_smart_cup_trial(record, recipe.smart_cup);
  if (record.kind == CellKind::kFood) return classify_food_trial(record);
  return classify_trial(record, recipe.signals);
}

TrialWriter::TrialWriter(const std::filesystem::path& path, std::size_t capacity,
                         StoreLimits limits)
    : capacity_(capacity), limits_(limits), path_(path) {
  std::promise<void> opened;
  auto ready = opened.get_future();
  thread_ = std::thread([this, &opened] {
    // Named for `top -H` (and the plant bench's CPU by thread).
    pthread_setname_np(pthread_self(), "pickcell-writer");
    std::unique_ptr<TrialStore> store;
    try {
      // This writer owns the trials: what a crash left running is aborted.
      store = std::make_unique<TrialStore>(path_, limits_, Recovery::kAbortInterrupted);
      opened.set_value();
    } catch (...) {
      opened.set_exception(std::current_exception());
      return;
    }
    // Writer state lives on this thread only.
    Cursor cursor;
    for (;;) {
      std::vector<Job> jobs;
      {
        std::unique_lock lock(mutex_);
        work_ready_.wait(lock, [&] { return stopping_ || !jobs_.empty(); });
        if (jobs_.empty()) return;  // stopping, and everything written
        // What is queued, up to a bound, in one batch. A cycle's start goes
        // alone: the cycle waits for its id.
        do {
          Job& next = jobs_.front();
          if (!jobs.empty() && std::holds_alternative<BeginCycle>(next)) break;
          if (std::holds_alternative<Samples>(next) || std::holds_alternative<ChamberSamples>(next))
            --queued_samples_;
          jobs.push_back(std::move(next));
          jobs_.pop_front();
        } while (!jobs_.empty() && jobs.size() < kMaxBatch &&
                 !std::holds_alternative<BeginCycle>(jobs.front()));
        busy_ = true;
      }
      write_jobs(*store, cursor, jobs);
      {
        std::lock_guard lock(mutex_);
        busy_ = false;
        if (jobs_.empty()) drained_.notify_all();
      }
    }
  });
  try {
    ready.get();
  } catch (...) {
    thread_.join();
    throw;
  }
}

void TrialWriter::write_jobs(TrialStore& store, Cursor& cursor, std::vector<Job>& jobs) {
  if (jobs.size() > 1) {
    // Group commit: one transaction for everything queued (a writer behind
    // a fast cell, or many cells on one disk, pays one commit, not one each).
    const Cursor before = cursor;
    std::vector<Written> written;
    bool all_written = false;
    try {
      store.begin_batch();
      all_written = write_in_order(store, cursor, jobs, &written);
      if (all_written) store.commit_batch();
    } catch (const std::exception&) {
      all_written = false;
    }
    if (all_written) {
      for (const Written& w : written) settle(w);
      return;
    }
    // Something in it failed: nothing of the batch is stored. Each again on
    // its own, so that only what fails is lost, and counted once.
    store.rollback_batch();
    cursor = before;
  }
  write_in_order(store, cursor, jobs, nullptr);
}

bool TrialWriter::write_in_order(TrialStore& store, Cursor& cursor, std::vector<Job>& jobs,
                                 std::vector<Written>* batch) {
  for (std::size_t k = 0; k < jobs.size(); ++k) {
    // A trial that ended before its start was written (a fast sim's
    // products): the start and the end in one write.
    std::optional<std::string> begun_utc;
    Job* job = &jobs[k];
    if (const auto* begin = std::get_if<BeginTrial>(job); begin && k + 1 < jobs.size()) {
      if (const auto* end = std::get_if<CompleteTrial>(&jobs[k + 1]);
          end && end->record.index == begin->index) {
        begun_utc = begin->started_utc;
        job = &jobs[++k];
      }
    }
    const Written w = write_job(store, cursor, *job, begun_utc);
    if (!batch) {
      settle(w);
    } else if (w.error) {
      return false;  // the batch is rolled back and done again job by job
    } else {
      batch->push_back(w);
    }
  }
  return true;
}

TrialWriter::Written TrialWriter::write_job(TrialStore& store, Cursor& cursor, Job& job,
                                            const std::optional<std::string>& begun_utc) {
  Written w;
  w.trial_record = std::holds_alternative<CompleteTrial>(job);
  try {
    if (auto* begin = std::get_if<BeginCycle>(&job)) {
      cursor.recipe = begin->recipe;
      try {
        cursor.version_id = store.save_recipe(cursor.recipe);
        cursor.cycle_id = store.start_cycle(cursor.version_id, begin->requested);
        begin->id.set_value(cursor.cycle_id);
      } catch (...) {
        cursor.cycle_id = 0;
        begin->id.set_exception(std::current_exception());
        throw;
      }
    } else if (auto* end = std::get_if<EndCycle>(&job)) {
      if (cursor.cycle_id) store.end_cycle(cursor.cycle_id, end->reason);
    } else if (auto* trial = std::get_if<BeginTrial>(&job)) {
      cursor.trial_id = store.begin_trial(cursor.cycle_id, cursor.version_id, cursor.recipe,
                                          trial->index, trial->started_utc);
    } else if (auto* samples = std::get_if<Samples>(&job)) {
      if (cursor.trial_id) store.append_samples(cursor.trial_id, samples->samples);
    } else if (auto* chambers = std::get_if<ChamberSamples>(&job)) {
      if (cursor.trial_id) store.append_chamber_samples(cursor.trial_id, chambers->samples);
    } else if (auto* unpicked = std::get_if<FoodUnpicked>(&job)) {
      store.add_food_unpicked(cursor.cycle_id, *unpicked);
    } else if (auto* change = std::get_if<StateChange>(&job)) {
      store.record_state(change->at_utc, change->state);
    } else if (auto* complete = std::get_if<CompleteTrial>(&job)) {
      const TrialRecord& record = complete->record;
      const Classification verdict = classify_for_store(record, cursor.recipe);
      // The cup analytics are the piston cups' (a pcb or food trial has no
      // cup traces, and the store keeps none for it).
      const TrialAnalytics analytics = record.kind != CellKind::kMeat
                                           ? TrialAnalytics{}
                                           : analyse_traces(record, cursor.recipe.signals);
      if (begun_utc) {
        cursor.trial_id = store.store_trial(cursor.cycle_id, cursor.version_id, cursor.recipe,
                                            record.index, *begun_utc, record, verdict, analytics);
      } else {
        if (!cursor.trial_id)
          cursor.trial_id =
              store.begin_trial(cursor.cycle_id, cursor.version_id, cursor.recipe, record.index);
        store.complete_trial(cursor.trial_id, record, verdict, analytics);
      }
      WrittenTrial written{cursor.trial_id,
                           cursor.cycle_id,
                           record.index,
                           cursor.recipe.name,
                           verdict,
                           record.duration_s(),
                           std::string(to_string(record.end)),
                           record.kind,
                           std::nullopt};
      if (record.smart_cup) written.jumps = record.smart_cup->jumps;
      w.trial = std::move(written);
      w.outbox_refused = store.outbox_refused();
      cursor.trial_id = 0;
    }
  } catch (const std::exception& e) {
    // The store rolled the write back; the cell runtime decides what to do.
    cursor.trial_id = 0;
    w.error = e.what();
  }
  return w;
}

void TrialWriter::settle(const Written& w) {
  if (w.trial && on_written_) on_written_(*w.trial);
  std::lock_guard lock(mutex_);
  if (w.error) {
    ++write_errors_;
    last_error_ = *w.error;
    if (w.trial_record) trial_write_failed_ = true;
  } else if (w.trial) {
    outbox_refused_ = w.outbox_refused;
    ++written_;
    trial_write_failed_ = false;
  }
}

TrialWriter::~TrialWriter() {
  {
    std::lock_guard lock(mutex_);
    stopping_ = true;
  }
  work_ready_.notify_all();
  if (thread_.joinable()) thread_.join();
}

void TrialWriter::enqueue(Job job) {
  {
    std::lock_guard lock(mutex_);
    if (std::holds_alternative<Samples>(job) || std::holds_alternative<ChamberSamples>(job)) {
      if (queued_samples_ >= capacity_) {
        ++samples_dropped_;
        return;
      }
      ++queued_samples_;
    }
    jobs_.push_back(std::move(job));
  }
  work_ready_.notify_one();
}

std::future<std::int64_t> TrialWriter::begin_cycle(const Recipe& recipe, int requested_trials) {
  BeginCycle begin{recipe, requested_trials, {}};
  auto id = begin.id.get_future();
  enqueue(std::move(begin));
  return id;
}

void TrialWriter::end_cycle(const std::string& reason) { enqueue(EndCycle{reason}); }

void TrialWriter::on_phase(std::uint64_t trial, const PhaseMarker& marker) {
  // A trial begins with its first capture; a regrasp's capture is the same trial.
  if (marker.phase == Phase::kCapture && marker.attempt == 1) enqueue(BeginTrial{trial, utc_now()});
}

void TrialWriter::on_vacuum(std::uint64_t, const std::vector<VacuumSample>& batch) {
  enqueue(Samples{batch});
}

void TrialWriter::on_chambers(std::uint64_t, const std::vector<pcb::ChamberSample>& batch) {
  enqueue(ChamberSamples{batch});
}

void TrialWriter::on_trial(const TrialRecord& record) { enqueue(CompleteTrial{record}); }

void TrialWriter::on_food_unpicked(FoodUnpicked product) { enqueue(std::move(product)); }

void TrialWriter::record_state(PackmlState state, std::string at_utc) {
  enqueue(StateChange{state, std::move(at_utc)});
}

std::int64_t TrialWriter::outbox_refused() const {
  std::lock_guard lock(mutex_);
  return outbox_refused_;
}

void TrialWriter::flush() {
  std::unique_lock lock(mutex_);
  drained_.wait(lock, [&] { return jobs_.empty() && !busy_; });
}

std::size_t TrialWriter::written() const {
  std::lock_guard lock(mutex_);
  return written_;
}

std::size_t TrialWriter::write_errors() const {
  std::lock_guard lock(mutex_);
  return write_errors_;
}

bool TrialWriter::trial_write_failed() const {
  std::lock_guard lock(mutex_);
  return trial_write_failed_;
}

std::string TrialWriter::last_error() const {
  std::lock_guard lock(mutex_);
  return last_error_;
}

std::size_t TrialWriter::samples_dropped() const {
  std::lock_guard lock(mutex_);
  return samples_dropped_;
}

}  // namespace pickcell::db

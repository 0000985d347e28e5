#include "pickcell/db/trial_writer.hpp"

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
    std::int64_t cycle_id = 0;
    std::int64_t version_id = 0;
    Recipe recipe;
    std::int64_t trial_id = 0;
    for (;;) {
      Job job;
      std::optional<std::string> begun_utc;  // set: the trial's start is not written yet
      {
        std::unique_lock lock(mutex_);
        work_ready_.wait(lock, [&] { return stopping_ || !jobs_.empty(); });
        if (jobs_.empty()) return;  // stopping, and everything written
        job = std::move(jobs_.front());
        jobs_.pop_front();
        if (std::holds_alternative<Samples>(job) || std::holds_alternative<ChamberSamples>(job))
          --queued_samples_;
        // A trial that ended before its start was written (a fast sim's
        // products): the start and the end in one transaction.
        if (const auto* begin = std::get_if<BeginTrial>(&job); begin && !jobs_.empty()) {
          if (auto* end = std::get_if<CompleteTrial>(&jobs_.front());
              end && end->record.index == begin->index) {
            begun_utc = begin->started_utc;
            job = std::move(*end);
            jobs_.pop_front();
          }
        }
        busy_ = true;
      }
      const bool trial_record = std::holds_alternative<CompleteTrial>(job);
      try {
        if (auto* begin = std::get_if<BeginCycle>(&job)) {
          recipe = begin->recipe;
          try {
            version_id = store->save_recipe(recipe);
            cycle_id = store->start_cycle(version_id, begin->requested);
            begin->id.set_value(cycle_id);
          } catch (...) {
            cycle_id = 0;
            begin->id.set_exception(std::current_exception());
            throw;
          }
        } else if (auto* end = std::get_if<EndCycle>(&job)) {
          if (cycle_id) store->end_cycle(cycle_id, end->reason);
        } else if (auto* trial = std::get_if<BeginTrial>(&job)) {
          trial_id =
              store->begin_trial(cycle_id, version_id, recipe, trial->index, trial->started_utc);
        } else if (auto* samples = std::get_if<Samples>(&job)) {
          if (trial_id) store->append_samples(trial_id, samples->samples);
        } else if (auto* chambers = std::get_if<ChamberSamples>(&job)) {
          if (trial_id) store->append_chamber_samples(trial_id, chambers->samples);
        } else if (auto* unpicked = std::get_if<FoodUnpicked>(&job)) {
          store->add_food_unpicked(cycle_id, *unpicked);
        } else if (auto* change = std::get_if<StateChange>(&job)) {
          store->record_state(change->at_utc, change->state);
        } else if (auto* complete = std::get_if<CompleteTrial>(&job)) {
          const TrialRecord& record = complete->record;
          const Classification verdict = classify_for_store(record, recipe);
          // The cup analytics are the piston cups' (a pcb trial has no cup traces).
          const TrialAnalytics analytics = record.kind != CellKind::kMeat
                                               ? TrialAnalytics{}
                                               : analyse_traces(record, recipe.signals);
          if (begun_utc) {
            trial_id = store->store_trial(cycle_id, version_id, recipe, record.index, *begun_utc,
                                          record, verdict, analytics);
          } else {
            if (!trial_id)
              trial_id = store->begin_trial(cycle_id, version_id, recipe, record.index);
            store->complete_trial(trial_id, record, verdict, analytics);
          }
          if (on_written_) {
            WrittenTrial written{trial_id,
                                 cycle_id,
                                 record.index,
                                 recipe.name,
                                 verdict,
                                 record.duration_s(),
                                 std::string(to_string(record.end)),
                                 record.kind,
                                 std::nullopt};
            if (record.smart_cup) written.jumps = record.smart_cup->jumps;
            on_written_(written);
          }
          trial_id = 0;
          std::lock_guard lock(mutex_);
          outbox_refused_ = store->outbox_refused();
          ++written_;
          trial_write_failed_ = false;
        }
      } catch (const std::exception& e) {
        // The store rolled the write back; the cell runtime decides what to do.
        trial_id = 0;
        std::lock_guard lock(mutex_);
        ++write_errors_;
        last_error_ = e.what();
        if (trial_record) trial_write_failed_ = true;
      }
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

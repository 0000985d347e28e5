#pragma once
// A CycleObserver that only enqueues: the cycle's signals go into bounded
// queues that the database writer and the stream fan-out drain on their own
// threads.

#include <cstdint>

#include "pickcell/core/cycle/bounded_queue.hpp"
#include "pickcell/core/cycle/pick_cycle.hpp"

namespace pickcell {

/// One batch of vacuum samples of one trial.
struct VacuumBatch {
  std::uint64_t trial = 0;
  std::vector<VacuumSample> samples;
};

/// A phase marker of one trial.
struct PhaseEvent {
  std::uint64_t trial = 0;
  PhaseMarker marker;
};

/// Hands every signal to a bounded queue and returns at once.
class QueueingObserver final : public CycleObserver {
 public:
  /// Capacities in items (batches, markers, records).
  QueueingObserver(std::size_t vacuum_batches, std::size_t phase_events, std::size_t trials)
      : vacuum_(vacuum_batches), phases_(phase_events), trials_(trials) {}

  void on_phase(std::uint64_t trial, const PhaseMarker& marker) override {
    phases_.push({trial, marker});
  }
  void on_vacuum(std::uint64_t trial, const std::vector<VacuumSample>& batch) override {
    vacuum_.push({trial, batch});
  }
  void on_trial(const TrialRecord& record) override { trials_.push(record); }

  BoundedQueue<VacuumBatch>& vacuum() { return vacuum_; }
  BoundedQueue<PhaseEvent>& phases() { return phases_; }
  BoundedQueue<TrialRecord>& trials() { return trials_; }

 private:
  BoundedQueue<VacuumBatch> vacuum_;
  BoundedQueue<PhaseEvent> phases_;
  BoundedQueue<TrialRecord> trials_;
};

}  // namespace pickcell

#pragma once
// The PCB cell's trials: seeded smart-cup trials on simulated boards
// (record_pcb_trial), one after another in cell time, paced to the runtime's
// speed. Hold, stop and abort act between trials; abort also within one.

#include <atomic>
#include <cstdint>

#include "pickcell/core/cell_kind.hpp"
#include "pickcell/core/cycle/bounded_queue.hpp"
#include "pickcell/core/pcb/smart_cup_trial.hpp"
#include "pickcell/server/cell/sim_trial_controls.hpp"
#include "pickcell/server/cell/stream_event.hpp"

namespace pickcell::server {

/// Where a PCB cycle's live signals go: every chamber sample, and the
/// capture and attempt events.
struct PcbLiveQueues {
  BoundedQueue<pcb::ChamberSample>& chambers;
  BoundedQueue<StreamEvent>& events;
};

/// The stream payloads of a trial's capture and of one attempt (see the contract's topics).
nlohmann::json capture_event(std::uint64_t trial, const pcb::SmartCupTrial& capture);
nlohmann::json attempt_event(std::uint64_t trial, const pcb::SmartCupAttempt& attempt);

class PcbTrialSource final : public SimTrialControls {
 public:
  /// Trial i's board is drawn from seed + i (as `pickcell sim` draws them).
  PcbTrialSource(std::uint64_t seed, double speed, StationKind station, PcbLiveQueues live)
      : seed_(seed), speed_(speed), station_(station), live_(live) {}

  void prepare(const Recipe& recipe) override;
  void arm() override;
  CycleSummary run(const Recipe& recipe, int trials, std::uint64_t first_index,
                   CycleObserver& observer) override;
  nlohmann::json drivers() const override;
  void renew() override {}  // every trial draws its own board: nothing runs out

  /// The seed of trial `index`'s board.
  std::uint64_t seed_of(std::uint64_t index) const { return seed_ + index; }

 private:
  class Relay;

  std::uint64_t seed_;
  double speed_;
  StationKind station_;
  PcbLiveQueues live_;
  /// Cell time goes on from trial to trial and from cycle to cycle.
  double cell_time_s_ = 0.0;
  bool prepared_ = false;
};

}  // namespace pickcell::server

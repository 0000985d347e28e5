#include "pickcell/server/cell/pcb_trial_source.hpp"

#include <algorithm>
#include <string>

#include "../json_numbers.hpp"
#include "pickcell/core/cycle/trial_end_rule.hpp"
#include "pickcell/core/ports/lifecycle.hpp"
#include "pickcell/drivers/sim/pcb/pcb_trials.hpp"
#include "pickcell/drivers/sim/sim_pacer.hpp"
#include "sim_drivers_json.hpp"

namespace pickcell::server {

using json = nlohmann::json;

namespace {

/// How long a held cell waits between looks at its commands (cell time).

json four(const std::array<double, 4>& p) { return json::array({p[0], p[1], p[2], p[3]}); }

}  // namespace

json capture_event(std::uint64_t trial, const pcb::SmartCupTrial& capture) {
  json outline = json::array();
  for (const Vec2& p : capture.board_outline_m) outline.push_back(xy(p));
  return {{"trial", trial},
          {"board_outline_m", std::move(outline)},
          {"first_grasp_xy_m", xy(capture.first_grasp_xy_m)}};
}

json attempt_event(std::uint64_t trial, const pcb::SmartCupAttempt& a) {
  return {{"trial", trial},
          {"attempt", a.attempt},
          {"t_s", a.t_s},
          {"cup_xy_m", xy(a.cup_xy_m)},
          {"cup_xy_at_capture_m", xy(a.cup_xy_at_capture_m)},
          {"direction", xy(a.direction)},
          {"grasp_pa", four(a.grasp_pa)},
          {"lifted_pa", four(a.lifted_pa)},
          {"held", a.held},
          {"jumps", a.attempt - 1}};
}

/// What one recorded trial reports, passed on: phases to the runtime's
/// observer (the writer, the stream, the progress), chamber samples and
/// attempts to the live queues, cell time to the pacer. An abort ends the
/// trial at the next tick.
class PcbTrialSource::Relay final : public sim::pcb::PcbTrialObserver {
 public:
  Relay(PcbTrialSource& source, CycleObserver& observer, sim::SimPacer& pacer, std::uint64_t trial)
      : source_(source), observer_(observer), pacer_(pacer), trial_(trial) {}
  void on_capture(const pcb::SmartCupTrial& trial) override {
    source_.live_.events.push({"capture", capture_event(trial_, trial)});
  }
  void on_phase(const PhaseMarker& marker) override { observer_.on_phase(trial_, marker); }
  void on_chamber(const pcb::ChamberSample& sample) override {
    source_.live_.chambers.push(sample);
    // The writer keeps them too, in batches, so a crash leaves the trace so far.
    batch_.push_back(sample);
    if (batch_.size() >= kWriterBatch) flush();
  }
  /// Hands the samples not yet passed on to the writer.
  void flush() {
    if (batch_.empty()) return;
    observer_.on_chambers(trial_, batch_);
    batch_.clear();
  }
  void on_attempt(const pcb::SmartCupAttempt& attempt) override {
    source_.live_.events.push({"attempt", attempt_event(trial_, attempt)});
  }
  bool on_time(double t_s) override {
    pacer_.pace(t_s);
    return !source_.aborting();
  }

 private:
  PcbTrialSource& source_;
  CycleObserver& observer_;
  sim::SimPacer& pacer_;
  std::uint64_t trial_;
  /// A quarter of a second at the sensors' 100 Hz.
  static constexpr std::size_t kWriterBatch = 25;
  std::vector<pcb::ChamberSample> batch_;
};

void PcbTrialSource::prepare(const Recipe& recipe) {
  // record_pcb_trial builds the recipe's scene (table or belt) for each board;
  // here only the recipe's board level is checked, so that a recipe that is no
  // board fails before its cycle runs.
  (void)sim::pcb::level_of(recipe.product);
  prepared_ = true;
}

void PcbTrialSource::arm() { reset_controls(); }

CycleSummary PcbTrialSource::run(const Recipe& recipe, int trials, std::uint64_t first_index,
                                 CycleObserver& observer) {
  // A pacer per cycle: its anchor is this cycle's first tick, not the last
  // cycle's, so a cell idle between cycles does not race to catch up.
  sim::SimPacer pacer(speed_);
  CycleSummary summary;
  summary.next_index = first_index;
  const auto ended = [&](CycleEnd end) {
    end_held();
    summary.end = end;
    return summary;
  };
  TrialEndRule ends;
  while (summary.trials_run < trials) {
    // Held: between trials, with no board on the cup. Cell time goes on.
    if (const auto end = wait_while_held(pacer, cell_time_s_)) return ended(*end);

    const std::uint64_t index = summary.next_index++;
    observer.on_trial_begin(index, cell_time_s_);
    Relay relay(*this, observer, pacer, index);
    const TrialRecord record =
        sim::pcb::record_pcb_trial(recipe, seed_of(index), index, cell_time_s_, &relay);
    relay.flush();
    cell_time_s_ = std::max(cell_time_s_, record.end_s);
    ++summary.trials_run;
    observer.on_trial(record);
    if (const auto end = ends.after(record.end)) return ended(*end);
    if (const auto end = interrupted()) return ended(*end);
  }
  return ended(CycleEnd::kCompleted);
}

json PcbTrialSource::drivers() const {
  if (!prepared_) return json::array();
  // A real station's devices report their own states (PcbPortTrialSource).
  if (station_ == StationKind::kBelt)
    return sim_drivers_json({{"robot", "sim_robot"},
                             {"chambers", "chamber_sensor"},
                             {"camera", "color_camera"},
                             {"conveyor", "conveyor"}});
  return sim_drivers_json(
      {{"robot", "sim_robot"}, {"chambers", "chamber_sensor"}, {"camera", "color_camera"}});
}

}  // namespace pickcell::server

#include "pickcell/server/cell/cell_runtime.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>

#include "pickcell/core/errors.hpp"
#include "pickcell/core/utc_time.hpp"
#include "pickcell/drivers/device_settings.hpp"
#include "pickcell/server/cell/device_factory.hpp"
#include "pickcell/server/cell/food_trial_source.hpp"
#include "pickcell/server/cell/meat_trial_source.hpp"
#include "pickcell/server/cell/pcb_port_trial_source.hpp"
#include "pickcell/server/cell/pcb_trial_source.hpp"

namespace pickcell::server {

using json = nlohmann::json;

namespace {

std::unique_ptr<TrialSource> source_for(const CellRuntimeOptions& o,
                                        BoundedQueue<VacuumSample>& vacuum,
                                        BoundedQueue<pcb::ChamberSample>& chambers,
                                        BoundedQueue<StreamEvent>& events, db::TrialWriter& writer,
                                        std::shared_ptr<FoodLiveView>& food_live) {
  if (!fits(o.tool, o.station)) {
    throw InvalidInput("a " + std::string(to_string(o.tool)) + " cannot work over a " +
                           std::string(to_string(o.station)),
                       "/cell");
  }
  const drivers::DeviceSettings devices = o.devices ? *o.devices : drivers::DeviceSettings{};
  switch (cell_kind_of(o.tool)) {
    case CellKind::kMeat:
      return std::make_unique<MeatTrialSource>(
          std::make_unique<DeviceFactory>(devices, o.seed, o.speed), vacuum);
    case CellKind::kPcb:
      // Any real device: core's cycle on the ports (pcb_device_factory.hpp
      // says which sets it runs on); all sim: the seeded harness.
      if (devices.any_real()) {
        return std::make_unique<PcbPortTrialSource>(
            std::make_unique<PcbDeviceFactory>(devices, o.station, o.seed), o.seed,
            PcbLiveQueues{chambers, events});
      }
      return std::make_unique<PcbTrialSource>(o.seed, o.speed, o.station,
                                              PcbLiveQueues{chambers, events});
    case CellKind::kFood:
      // No real food device exists (no three-finger gripper, food camera or
      // belt driver): a config naming one is refused rather than half run.
      if (devices.any_real()) {
        throw InvalidInput(
            "the food cell runs on the simulated cell only: pickcell has no driver for a "
            "three-finger gripper, a food camera or a food belt; set every drivers entry to sim",
            "/drivers");
      }
      food_live = std::make_shared<FoodLiveView>();
      return std::make_unique<FoodTrialSource>(
          o.seed, o.speed, events, food_live,
          [&writer](db::FoodUnpicked product) { writer.on_food_unpicked(std::move(product)); },
          o.food_frame_period_s.value_or(FoodTrialSource::kFramePeriod_s));
  }
  throw InvalidInput("no cell of that kind", "/cell");
}

/// "a smart_cup over a table"
std::string cell_words(Tool tool, StationKind station) {
  return "a " + std::string(to_string(tool)) + " over a " + std::string(to_string(station));
}

}  // namespace

CellRuntime::CellRuntime(CellRuntimeOptions options)
    : options_(std::move(options)),
      live_samples_(options_.live_samples),
      events_(options_.events),
      live_chambers_(options_.live_chambers),
      writer_(options_.db, 64, db::StoreLimits{0, options_.outbox_max_rows}),
      packml_(events_) {
  // The state history OEE reads: this start first, so that a span never
  // runs across a restart.
  writer_.record_state(PackmlState::kIdle, utc_now());
  packml_.on_state_change(
      [this](PackmlState state, const std::string& at) { writer_.record_state(state, at); });
  auto source = source_for(options_, live_samples_, live_chambers_, events_, writer_, food_live_);
  simulated_ = source->simulated();
  // Real devices run in real time, whatever the sim speed says.
  if (!simulated_) options_.speed = 1.0;
  writer_.on_written([this](const db::WrittenTrial& trial) { on_written(trial); });
  worker_ = std::make_unique<CycleWorker>(packml_, writer_, events_, progress_, plan_latency_,
                                          std::move(source));
}

CellRuntime::~CellRuntime() {
  shutdown(2.0);
  worker_.reset();
}

void CellRuntime::check_fits(const Recipe& recipe) const {
  if (recipe.tool == options_.tool && recipe.station == options_.station) return;
  throw RecipeForAnotherCell(recipe.name + " is for " + cell_words(recipe.tool, recipe.station) +
                             "; this cell is " + cell_words(options_.tool, options_.station));
}

void CellRuntime::select_recipe(std::int64_t recipe_id, int version, const Recipe& recipe) {
  check_fits(recipe);
  std::lock_guard lock(packml_.mutex());
  if (packml_cycle_active(packml_.state()))
    throw StateError("a cycle is running; select a recipe when the cell is not executing");
  recipe_ = SelectedRecipe{recipe_id, version, recipe};
}

std::int64_t CellRuntime::start_cycle(std::int64_t recipe_id, int version, const Recipe& recipe,
                                      int trials) {
  check_fits(recipe);
  PackmlState before;
  {
    std::lock_guard lock(packml_.mutex());
    if (!packml_transition(packml_.state(), PackmlCommand::kStart)) {
      throw StateError(std::string("the cell is ") + std::string(to_string(packml_.state())) +
                       "; a cycle starts from Idle or Complete");
    }
    if (std::string why = worker_->why_not_start(); !why.empty()) throw StateError(why);
    before = packml_.state();
    recipe_ = SelectedRecipe{recipe_id, version, recipe};
    // From here a stop or abort cancels this cycle, even before it is queued.
    worker_->expect_job();
    packml_.set_state(PackmlState::kStarting);
  }
  std::int64_t cycle_id = 0;
  try {
    cycle_id = writer_.begin_cycle(recipe, trials).get();
  } catch (...) {
    std::lock_guard lock(packml_.mutex());
    packml_.set_state(before);
    throw;
  }
  std::lock_guard lock(packml_.mutex());
  progress_.cycle = CycleProgress{cycle_id, recipe_id, recipe.name, trials, 0, 0, "", ""};
  worker_->submit(CycleJob{cycle_id, recipe, trials});
  return cycle_id;
}

void CellRuntime::command(PackmlCommand command) {
  std::lock_guard lock(packml_.mutex());
  packml_.command(command, *worker_);
}

void CellRuntime::poll() {
  std::lock_guard lock(packml_.mutex());
  last_poll_ = std::chrono::steady_clock::now();
  if (packml_.state() == PackmlState::kHolding && worker_->held())
    packml_.set_state(PackmlState::kHeld);
  CellCounters& counters = progress_.counters;
  counters.writer_samples_dropped = writer_.samples_dropped();
  const std::size_t errors = writer_.write_errors();
  if (errors > counters.writer_errors) {
    packml_.raise_alarm("error", "db_write",
                        "the trial database could not be written: " + writer_.last_error());
  }
  counters.writer_errors = errors;
  // One alarm until a reset acknowledges it, however many trials miss the outbox.
  if (const std::int64_t refused = writer_.outbox_refused(); refused > outbox_refused_) {
    const auto& alarms = packml_.alarms();
    if (std::none_of(alarms.begin(), alarms.end(),
                     [](const Alarm& a) { return a.code == "mqtt_outbox_full"; })) {
      packml_.raise_alarm("warning", "mqtt_outbox_full",
                          "the MQTT outbox is full (" + std::to_string(options_.outbox_max_rows) +
                              " unsent trials): trials are stored but not queued for the broker");
    }
    outbox_refused_ = refused;
  }
}

void CellRuntime::on_written(const db::WrittenTrial& trial) {
  // On the writer thread: a short lock and a queue push, nothing more.
  const std::string outcome(to_string(trial.verdict.outcome));
  json result = {{"id", trial.id},
                 {"cycle_id", trial.cycle_id},
                 {"index", trial.index},
                 {"recipe", trial.recipe},
                 {"outcome", outcome},
                 {"reason", trial.verdict.reason},
                 {"confidence", trial.verdict.confidence},
                 {"cup", trial.verdict.cup >= 0 ? json(trial.verdict.cup) : json()},
                 {"duration_s", trial.duration_s},
                 {"end", trial.end},
                 {"at_utc", utc_now()}};
  {
    std::lock_guard lock(packml_.mutex());
    progress_.last_trial = result;
    CellCounters& counters = progress_.counters;
    ++counters.trials_by_outcome[outcome];
    packml_.count_trial(trial.verdict.outcome);
    ++counters.trials;
    counters.trial_seconds_sum += trial.duration_s;
  }
  events_.push({"trial", std::move(result)});
}

void CellRuntime::shutdown(double grace_s) {
  if (worker_) worker_->shutdown_cycle(grace_s);
  writer_.flush();
}

std::vector<TrialStart> CellRuntime::recent_trial_starts() const {
  std::lock_guard lock(packml_.mutex());
  return {progress_.trial_starts.begin(), progress_.trial_starts.end()};
}

std::uint64_t trial_at(const std::vector<TrialStart>& starts, double t_s) {
  for (auto it = starts.rbegin(); it != starts.rend(); ++it) {
    if (it->start_s <= t_s) return it->trial;
  }
  return starts.empty() ? 0 : starts.front().trial;
}

PackmlState CellRuntime::state() const {
  std::lock_guard lock(packml_.mutex());
  return packml_.state();
}

bool CellRuntime::recipe_running(std::int64_t recipe_id) const {
  std::lock_guard lock(packml_.mutex());
  return packml_cycle_active(packml_.state()) && progress_.cycle.recipe_id == recipe_id;
}

CellView CellRuntime::view() const {
  CellView v;
  v.tool = options_.tool;
  v.station = options_.station;
  v.speed = options_.speed;
  v.simulated = simulated_;
  std::lock_guard lock(packml_.mutex());
  v.state = packml_.state();
  v.recipe = recipe_;
  v.cycle = progress_.cycle;
  v.last_trial = progress_.last_trial;
  v.drivers = progress_.drivers;
  v.alarms = packml_.alarms();
  return v;
}

std::optional<json> CellRuntime::cycle_progress(std::int64_t cycle_id) const {
  std::lock_guard lock(packml_.mutex());
  const CycleProgress& c = progress_.cycle;
  if (c.id != cycle_id) return std::nullopt;
  return json{{"running", c.end.empty()},
              {"trials_done", c.done},
              {"last_phase", c.phase.empty() ? json() : json(c.phase)}};
}

CellHealth CellRuntime::health() const {
  CellHealth health;
  health.trial_write_failed = writer_.trial_write_failed();
  std::lock_guard lock(packml_.mutex());
  health.state = packml_.state();
  health.alarms = packml_.alarms();
  // The drivers' states as the cycle last published them: reading the ports
  // here would race with the cycle thread that drives them.
  const std::string error(to_string(LifecycleState::kError));
  for (const json& device : progress_.drivers) {
    if (device.value("state", "") == error) health.devices_in_error.push_back(device["device"]);
  }
  if (last_poll_) {
    health.since_poll_s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - *last_poll_).count();
  }
  return health;
}

plant::PackTags CellRuntime::pack_tags() const {
  std::lock_guard lock(packml_.mutex());
  return packml_.pack_tags();
}

CellCounters CellRuntime::counters() const {
  std::lock_guard lock(packml_.mutex());
  return progress_.counters;
}

}  // namespace pickcell::server

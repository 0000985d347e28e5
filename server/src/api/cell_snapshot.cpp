#include "pickcell/server/api/cell_snapshot.hpp"

#include "pickcell/server/cell/packml_controller.hpp"

namespace pickcell::server {

using json = nlohmann::json;

json cell_snapshot(const CellView& v) {
  json commands = json::array();
  for (PackmlCommand c : {PackmlCommand::kStart, PackmlCommand::kHold, PackmlCommand::kResume,
                          PackmlCommand::kStop, PackmlCommand::kAbort, PackmlCommand::kReset}) {
    if (packml_transition(v.state, c)) commands.push_back(std::string(to_string(c)));
  }
  json alarms = json::array();
  for (const Alarm& a : v.alarms) alarms.push_back(alarm_json(a));
  json recipe;
  if (v.recipe) {
    const Recipe& r = v.recipe->recipe;
    recipe = {{"id", v.recipe->id},
              {"name", r.name},
              {"version", v.recipe->version},
              {"product", std::string(to_string(r.product))},
              {"tool", std::string(to_string(r.tool))},
              {"station", std::string(to_string(r.station))},
              {"strategy", strategy_label(r)}};
  }
  json cycle;
  const CycleProgress& c = v.cycle;
  if (c.id) {
    cycle = {{"id", c.id},
             {"recipe", c.recipe},
             {"requested_trials", c.requested},
             {"trials_done", c.done},
             {"current_trial", c.end.empty() ? json(c.trial) : json()},
             {"last_phase", c.phase.empty() ? json() : json(c.phase)},
             {"running", c.end.empty()},
             {"end", c.end.empty() ? json() : json(c.end)}};
  }
  return {{"state", std::string(to_string(v.state))},
          {"kind", std::string(to_string(cell_kind_of(v.tool)))},
          {"tool", std::string(to_string(v.tool))},
          {"station", std::string(to_string(v.station))},
          {"mode", "Production"},
          {"simulated", v.simulated},
          {"speed", v.speed == 0.0 ? json("max") : json(v.speed)},
          {"recipe", recipe},
          {"cycle", cycle},
          {"last_trial", v.last_trial},
          {"drivers", v.drivers},
          {"alarms", alarms},
          {"commands", commands}};
}

}  // namespace pickcell::server

#pragma once
// The smart-cup configurations the calibration checks (the recipes
// pcb-l{1,2}-{table,belt}-{haptic,random}, -adaptive and -tracking), with
// the PCB paper's numbers (Figs. 9-10).

#include <vector>

#include "pickcell/core/pcb/smart_cup_params.hpp"
#include "pickcell/drivers/sim/pcb/pcb_trials.hpp"

namespace pickcell::sim::pcb {

struct PcbConfig {
  const char* name;
  BoardLevel level;
  pickcell::pcb::SmartCupParams params;
  double paper_first_pct;  ///< negative: the paper gives none
  double paper_final_pct;
};

inline pickcell::pcb::SmartCupParams pcb_params(pickcell::pcb::Station station,
                                                pickcell::pcb::JumpDirection direction) {
  pickcell::pcb::SmartCupParams p;
  p.station = station;
  p.direction = direction;
  p.noise_threshold_pa = station == pickcell::pcb::Station::kBelt ? 18.0 : 10.0;
  return p;
}

inline std::vector<PcbConfig> pcb_configs() {
  using pickcell::pcb::JumpDirection;
  using pickcell::pcb::Station;
  std::vector<PcbConfig> out = {
      {"pcb-l1-table-haptic", BoardLevel::kBaseplate,
       pcb_params(Station::kTable, JumpDirection::kHaptic), 75.0, 92.9},
      {"pcb-l1-table-random", BoardLevel::kBaseplate,
       pcb_params(Station::kTable, JumpDirection::kRandom), 75.9, 91.1},
      {"pcb-l2-table-haptic", BoardLevel::kRaw, pcb_params(Station::kTable, JumpDirection::kHaptic),
       10.0, 50.0},
      {"pcb-l2-table-random", BoardLevel::kRaw, pcb_params(Station::kTable, JumpDirection::kRandom),
       10.0, 22.6},
      {"pcb-l1-belt-haptic", BoardLevel::kBaseplate,
       pcb_params(Station::kBelt, JumpDirection::kHaptic), 67.8, 84.6},
      {"pcb-l1-belt-random", BoardLevel::kBaseplate,
       pcb_params(Station::kBelt, JumpDirection::kRandom), 68.6, 78.4},
      {"pcb-l2-belt-haptic", BoardLevel::kRaw, pcb_params(Station::kBelt, JumpDirection::kHaptic),
       9.5, 26.2},
      {"pcb-l2-belt-random", BoardLevel::kRaw, pcb_params(Station::kBelt, JumpDirection::kRandom),
       9.5, 22.6},
  };
  PcbConfig adaptive{"pcb-l2-table-adaptive", BoardLevel::kRaw,
                     pcb_params(Station::kTable, JumpDirection::kHaptic), -1.0, -1.0};
  adaptive.params.adaptive_step = true;
  out.push_back(adaptive);
  PcbConfig tracking{"pcb-l2-belt-tracking", BoardLevel::kRaw,
                     pcb_params(Station::kBelt, JumpDirection::kHaptic), -1.0, -1.0};
  tracking.params.track_belt_during_pause = true;
  out.push_back(tracking);
  return out;
}

}  // namespace pickcell::sim::pcb

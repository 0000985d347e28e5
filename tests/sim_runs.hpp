#pragma once
// Test helper: run trials on the simulated cell and count the sim's verdicts.

#include <map>
#include <string>

#include "pickcell/core/cycle/pick_cycle.hpp"
#include "pickcell/core/recipe_library.hpp"
#include "pickcell/drivers/sim/sim_rig.hpp"

namespace pickcell::test {

/// Counts of the sim's ground-truth outcomes over a run.
struct OutcomeCounts {
  int trials = 0;
  std::map<std::string, int> by_class;  ///< "S", "FL", "FM", "FML", "none"
  int count(const std::string& c) const {
    auto it = by_class.find(c);
    return it == by_class.end() ? 0 : it->second;
  }
  double rate(const std::string& c) const {
    return trials ? static_cast<double>(count(c)) / trials : 0.0;
  }
  double failure_rate() const { return rate("FL") + rate("FM") + rate("FML"); }
};

inline OutcomeCounts run_sim(const Recipe& recipe, int trials, std::uint64_t seed,
                             const CycleSettings& settings = CycleSettings{}) {
  sim::SimRig rig(recipe, seed, 0.0, settings);
  OutcomeCounts counts;
  for (int i = 0; i < trials; ++i) {
    rig.cycle.run_trial(recipe, static_cast<std::uint64_t>(i));
    counts.by_class[std::string(sim::to_string(rig.cell.world().ground_truth().outcome))]++;
    ++counts.trials;
  }
  return counts;
}

inline Recipe recipe(const std::string& name) { return *builtin_recipe(name); }

}  // namespace pickcell::test

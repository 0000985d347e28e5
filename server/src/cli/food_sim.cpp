#include "food_sim.hpp"

#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>

#include "pickcell/drivers/sim/food/food_batch.hpp"

namespace pickcell::cli {

int run_food_sim(const Recipe& recipe, const FoodSimOptions& options) {
  sim::food::FoodBatchOptions batch;
  batch.trials = options.trials;
  batch.seed = options.seed;
  batch.size_offset.width_m = options.width_offset;
  food::FoodCellParams params = recipe.food;
  if (!options.grasp.empty()) params.grasp = food::grasp_mode_from_string(options.grasp);
  if (options.reject_size_deviation >= 0.0)
    params.reject_size_deviation = options.reject_size_deviation;
  const sim::food::FoodBatchResult r = sim::food::run_food_batch(params, batch);
  if (options.json) {
    nlohmann::json failures = nlohmann::json::object();
    for (const auto& [end, n] : r.failures) failures[end] = n;
    const nlohmann::json out = {{"recipe", recipe.name},
                                {"kind", std::string(to_string(recipe.kind()))},
                                {"trials", r.trials},
                                {"seed", options.seed},
                                {"width_offset", options.width_offset},
                                {"grasp", std::string(food::to_string(params.grasp))},
                                {"reject_size_deviation", params.reject_size_deviation},
                                // The presence sensor checks after the lift: a
                                // grip never made or lost on the way is FL.
                                {"outcomes", {{"S", r.held}, {"FL", r.failed}}},
                                {"failures", failures},
                                {"rejected", r.rejected()},
                                {"rejected_size", r.rejected_size},
                                {"rejected_infeasible", r.rejected_infeasible},
                                {"rejected_risk", r.rejected_risk},
                                {"missed", r.missed},
                                {"failure_rate", r.failure_rate()},
                                {"products_per_min", r.products_per_min},
                                {"comms_share", r.comms_share},
                                {"mean_span_m", r.mean_span_m},
                                {"mean_imbalance_n", r.mean_imbalance_n},
                                {"level", std::string(food::to_string(recipe.food.level))},
                                {"handling", std::string(food::to_string(recipe.food.handling))}};
    std::cout << out.dump(2) << "\n";
    return 0;
  }
  std::printf("%-30s %6s %6s %6s %9s %8s %7s %9s %7s\n", "recipe", "trials", "S", "FL", "FL rate",
              "rejected", "missed", "per min", "comms");
  std::printf("%-30s %6d %6d %6d %8.2f%% %8d %7d %9.1f %6.1f%%\n", recipe.name.c_str(), r.trials,
              r.held, r.failed, 100.0 * r.failure_rate(), r.rejected(), r.missed,
              r.products_per_min, 100.0 * r.comms_share);
  std::printf("  rejected: size %d, infeasible grasp %d, risk %d\n", r.rejected_size,
              r.rejected_infeasible, r.rejected_risk);
  for (const auto& [end, n] : r.failures) std::printf("  failed: %s %d\n", end.c_str(), n);
  std::printf(
      "%s grasp; mean span %.2f m, mean imbalance %.2f N; outcomes from the presence sensor\n",
      std::string(food::to_string(params.grasp)).c_str(), r.mean_span_m, r.mean_imbalance_n);
  return 0;
}

}  // namespace pickcell::cli

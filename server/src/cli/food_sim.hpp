#pragma once
// `pickcell sim` for a food recipe (tool three_finger): the seeded batch on
// the simulated belt, printed as the counts the food paper reports.

#include <cstdint>
#include <string>

#include "pickcell/core/recipe.hpp"

namespace pickcell::cli {

struct FoodSimOptions {
  int trials = 500;
  std::uint64_t seed = 1;
  bool json = false;
  double width_offset = 0.0;  ///< the products' mean width off the model's (relative)
  /// "fixed" or "adaptive" instead of the recipe's grasp; empty keeps the recipe's.
  std::string grasp;
  /// The size rejection limit instead of the recipe's (0: reject none); negative keeps the
  /// recipe's.
  double reject_size_deviation = -1.0;
};

/// Prints the batch; returns the exit code. Throws pickcell::Error for bad input.
int run_food_sim(const Recipe& recipe, const FoodSimOptions& options);

}  // namespace pickcell::cli

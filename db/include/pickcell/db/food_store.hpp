#pragma once
// The food cell's part of the trial store (v11; db/SCHEMA.md): each picked
// product's row beside its trial (food_trials), the products that never
// became a trial (rejected at the camera or missed by the robot:
// food_unpicked), and the reads the console and the Statistics page make.

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace pickcell::db {

/// What became of a product that was not picked.
/// (rejected_infeasible: the grasp planned on the measured outline left the
/// grasp ring or a friction cone, so it was not executed; v12.)
enum class FoodUnpickedFate { kRejectedSize, kRejectedInfeasible, kRejectedRisk, kMissed };
std::string_view to_string(FoodUnpickedFate fate);

/// A product rejected at the camera or missed by the robot: not a trial, but
/// counted (one row each, so the counts survive a restart and the rejected
/// products' deviations can be set against the failures).
struct FoodUnpicked {
  std::string recipe;
  std::string product;
  int product_index = 0;
  FoodUnpickedFate fate = FoodUnpickedFate::kMissed;
  double size_deviation = 0.0;  ///< measured at the camera
};

/// The food cell's counts over every stored cycle (or one).
struct FoodCounts {
  long trials = 0;  ///< picked products (completed trials of kind food)
  long held = 0;    ///< S
  long failed = 0;  ///< FL
  long rejected_size = 0;
  long rejected_infeasible = 0;
  long rejected_risk = 0;
  long missed = 0;
  long rejected() const { return rejected_size + rejected_infeasible + rejected_risk; }
};

/// One bin of failure against measured size deviation: [lo, hi).
struct FoodDeviationBin {
  double lo = 0.0;
  double hi = 0.0;
  long trials = 0;    ///< picked products whose deviation is in the bin
  long failed = 0;    ///< of those, FL
  long rejected = 0;  ///< products rejected for their size in the bin (not trials)
};

/// How the size-deviation statistics are binned and filtered.
struct FoodDeviationQuery {
  double bin_width = 0.01;  ///< relative deviation per bin
  double max = 0.15;        ///< deviations at or past it go into the last bin
  std::string recipe;       ///< empty: every food recipe
};

}  // namespace pickcell::db

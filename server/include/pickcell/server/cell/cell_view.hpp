#pragma once
// A copy of what GET /cell shows, taken under the runtime's lock; the
// document itself is the API's (server/api/cell_snapshot.hpp).

#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <vector>

#include "pickcell/core/cell_kind.hpp"
#include "pickcell/core/cycle/packml_state.hpp"
#include "pickcell/core/recipe.hpp"
#include "pickcell/server/cell/cell_status.hpp"

namespace pickcell::server {

/// The recipe the next cycle runs when none is named.
struct SelectedRecipe {
  std::int64_t id = 0;
  int version = 0;
  Recipe recipe;
};

struct CellView {
  PackmlState state = PackmlState::kIdle;
  Tool tool = Tool::kPistonCups;
  StationKind station = StationKind::kMeatBox;
  double speed = 1.0;     ///< 0: as fast as possible
  bool simulated = true;  ///< every device is the sim's
  std::optional<SelectedRecipe> recipe;
  CycleProgress cycle;
  nlohmann::json last_trial;
  nlohmann::json drivers = nlohmann::json::array();
  std::vector<Alarm> alarms;
};

}  // namespace pickcell::server

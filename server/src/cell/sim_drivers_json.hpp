#pragma once
// GET /cell's `drivers` rows for a cell whose devices are all simulated:
// rebuilt with each product or board, they cannot fail, so each is active
// with no message. Private to server/src/cell.

#include <initializer_list>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>

#include "pickcell/core/ports/lifecycle.hpp"

namespace pickcell::server {

/// One row per (device, name), driver "sim".
inline nlohmann::json sim_drivers_json(
    std::initializer_list<std::pair<const char*, const char*>> devices) {
  nlohmann::json rows = nlohmann::json::array();
  const std::string active(to_string(LifecycleState::kActive));
  for (const auto& [device, name] : devices)
    rows.push_back({{"device", device},
                    {"name", name},
                    {"driver", "sim"},
                    {"state", active},
                    {"message", ""}});
  return rows;
}

}  // namespace pickcell::server

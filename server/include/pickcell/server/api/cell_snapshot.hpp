#pragma once
// GET /cell's document (also the answer to the cell's commands): the PackML
// state and the commands allowed in it, the cell, the selected recipe, the
// running or last cycle, the last trial, each device with its driver and
// lifecycle state, and the active alarms.

#include <nlohmann/json.hpp>

#include "pickcell/server/cell/cell_view.hpp"

namespace pickcell::server {

nlohmann::json cell_snapshot(const CellView& view);

}  // namespace pickcell::server

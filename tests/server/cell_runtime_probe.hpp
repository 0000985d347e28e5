#pragma once
// Test helper: read a CellRuntime as a client does (cell_snapshot, GET /cell),
// and wait for it while polling it as the stream pump does.

#include <chrono>
#include <nlohmann/json.hpp>
#include <string>

#include "eventually.hpp"
#include "pickcell/server/api/cell_snapshot.hpp"
#include "pickcell/server/cell/cell_runtime.hpp"

namespace pickcell::test {

/// Polls the cell until `done`, or `timeout_s` passed; the last look decides.
template <typename Pred>
bool cell_eventually(server::CellRuntime& cell, Pred done, double timeout_s) {
  return eventually(
      [&] {
        cell.poll();
        return done();
      },
      std::chrono::milliseconds(static_cast<long>(timeout_s * 1000.0)),
      std::chrono::milliseconds(2));
}

/// Polls the cell until it is in `state`, or `timeout_s` passed.
inline bool cell_reaches(server::CellRuntime& cell, PackmlState state, double timeout_s = 60) {
  return cell_eventually(
      cell, [&] { return cell.state() == state; }, timeout_s);
}

/// The device `role` as GET /cell lists it, or null.
inline nlohmann::json cell_device(const server::CellRuntime& cell, const std::string& role) {
  const nlohmann::json snapshot = server::cell_snapshot(cell.view());
  for (const nlohmann::json& d : snapshot["drivers"])
    if (d["device"] == role) return d;
  return {};
}

}  // namespace pickcell::test

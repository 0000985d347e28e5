#pragma once
// What GET /health answers, so that a plant monitor can alert on it:
//   "ok"       200  nothing to report
//   "degraded" 200  someone should look: a database-write alarm not yet reset,
//                   a device in Error
//   "failing"  503  trials are not being stored (the latest could not be
//                   written), or nothing supervises the cell any more
// with `reasons`, each {code, message}. The endpoint is public: the messages
// are our own words, never a driver's or the database's error text (those are
// in the log and in GET /cell).

#include <nlohmann/json.hpp>

#include "pickcell/server/cell/cell_runtime.hpp"
#include "pickcell/server/http/http_types.hpp"

namespace pickcell::server {

/// Longer than this since poll() means nothing raises the cell's alarms any
/// more: the stream pump's timer, which calls it every 20 ms, died or hangs.
inline constexpr double kSupervisionStaleS = 5.0;

struct HealthReport {
  http::status status = http::status::ok;
  nlohmann::json body;  ///< {"status", "cell", "reasons"}
};

HealthReport health_report(const CellHealth& health);

}  // namespace pickcell::server

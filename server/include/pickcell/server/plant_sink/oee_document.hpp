#pragma once
// A cell's retained `oee` document (server/src/plant/oee_report.cpp,
// oee_json), checked: what the sink keeps of it besides the document itself,
// the periods of plant_oee_periods (db/PLANT.md, "OEE history"). Pure: no
// database.

#include <nlohmann/json_fwd.hpp>
#include <optional>
#include <string>
#include <vector>

#include "pickcell/core/plant/utc_instant.hpp"

namespace pickcell::plant {

/// One entry of `groups`: a shift (or a day) clipped to the document's range.
struct OeePeriod {
  std::string group;                 ///< "2026-12-14/early" or "2026-12-14"
  std::string day;                   ///< the day the shift started
  std::optional<std::string> shift;  ///< none by day
  UtcMs from = 0, to = 0;            ///< from_utc, to_utc
  double planned_s = 0, execute_s = 0;
  long trials = 0, s = 0, fl = 0, fm = 0, fml = 0;
  std::optional<double> picks_per_min, rated_picks_per_min;
  std::optional<double> availability, performance, quality, oee;
};

/// The document's own fields and its well-formed periods.
struct OeeDocument {
  std::string group_by;  ///< "shift" or "day"
  UtcMs from = 0;        ///< from_utc: the UTC day's start
  /// to_utc: when the cell computed it, the order of two documents of a cell
  /// (a newer one is never overwritten by an older one).
  UtcMs to = 0;
  std::vector<OeePeriod> periods;
  /// A malformed entry of `groups` is left out, and why is here
  /// ("groups/2: execute_s is more than planned_s"); the rest is kept.
  std::vector<std::string> skipped;
};

/// Checks `document`. Throws InvalidInput when the document itself is not an
/// oee document (not an object; group_by not shift or day; from_utc or to_utc
/// missing, not a UTC time of 2000 to 2099, or in the wrong order; groups not
/// an array). A malformed group is skipped (OeeDocument::skipped), not thrown.
OeeDocument parse_oee_document(const nlohmann::json& document);

}  // namespace pickcell::plant

#pragma once
// Wall-clock timestamps for records people read (trials, audit, alarms).

#include <string>

namespace pickcell {

/// Now, as ISO-8601 UTC with milliseconds ("2026-12-14T13:02:09.123Z").
std::string utc_now();

}  // namespace pickcell

#pragma once
// Ending the cycles a crash left open. Private to db/.

#include <SQLiteCpp/Database.h>

namespace pickcell::db {

/// What an interrupted cycle's end_detail says.
inline constexpr const char* kInterruptedCycleDetail = "the server stopped during the cycle";

/// Ends every cycle without an end (ended_utc NULL) as `aborted`, with
/// kInterruptedCycleDetail; returns how many. Its ended_utc is the last time the
/// file holds for it: its latest trial start or end, or its own start when it
/// had no trial. (The process stopped soon after that; the restart can come
/// hours later.) Runs in the caller's transaction: the trial writer calls it
/// at start, with the interrupted trials' recovery.
int close_interrupted_cycles(SQLite::Database& db);

}  // namespace pickcell::db

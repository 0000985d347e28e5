#include "cycle_recovery.hpp"

#include <SQLiteCpp/Statement.h>

namespace pickcell::db {

int close_interrupted_cycles(SQLite::Database& db) {
  // All *_utc values share one ISO-8601 format, so max() on the text is the
  // latest time. A scalar max() with a NULL argument is NULL: hence coalesce.
  SQLite::Statement close(db, R"sql(
    UPDATE cycles SET
      end_reason = 'aborted',
      end_detail = ?,
      ended_utc = max(started_utc, coalesce(
        (SELECT max(max(t.started_utc, coalesce(t.ended_utc, '')))
         FROM trials t WHERE t.cycle_id = cycles.id), ''))
    WHERE ended_utc IS NULL)sql");
  close.bind(1, kInterruptedCycleDetail);
  return close.exec();
}

}  // namespace pickcell::db

#pragma once
// TrialStore::guarded, shared by the files that implement TrialStore. Private to db/.

#include <SQLiteCpp/Exception.h>
#include <SQLiteCpp/Transaction.h>

#include <optional>

#include "pickcell/core/errors.hpp"
#include "pickcell/db/trial_store.hpp"

namespace pickcell::db {

template <typename Write>
auto TrialStore::guarded(const char* what, Write&& write) -> decltype(write()) {
  try {
    return write();
  } catch (const SQLite::Exception& e) {
    // The failed write's transaction has been rolled back by its guard,
    // with any outbox row it had counted.
    outbox_bound_.reset();
    throw IoError(path_ + ": cannot " + what + " (" + e.what() + ")");
  }
}

/// One write's transaction: BEGIN IMMEDIATE ... COMMIT of its own (rolled
/// back if not committed), or nothing inside a batch (TrialStore::begin_batch),
/// whose commit is then its commit.
class WriteTransaction {
 public:
  WriteTransaction(SQLite::Database& db, bool in_batch) {
    if (!in_batch) transaction_.emplace(db, SQLite::TransactionBehavior::IMMEDIATE);
  }
  void commit() {
    if (transaction_) transaction_->commit();
  }

 private:
  std::optional<SQLite::Transaction> transaction_;
};

}  // namespace pickcell::db

#pragma once
// TrialStore::guarded, shared by the files that implement TrialStore. Private to db/.

#include <SQLiteCpp/Exception.h>

#include "pickcell/core/errors.hpp"
#include "pickcell/db/trial_store.hpp"

namespace pickcell::db {

template <typename Write>
auto TrialStore::guarded(const char* what, Write&& write) -> decltype(write()) {
  try {
    return write();
  } catch (const SQLite::Exception& e) {
    // The failed write's transaction has been rolled back by its guard.
    throw IoError(path_ + ": cannot " + what + " (" + e.what() + ")");
  }
}

}  // namespace pickcell::db

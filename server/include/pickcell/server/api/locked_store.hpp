#pragma once
// The request threads' connection to the trial database: one TrialStore under
// a lock (SQLite in WAL mode lets it read while the cell's writer writes).

#include <filesystem>
#include <mutex>

#include "pickcell/db/trial_store.hpp"

namespace pickcell::server {

class LockedStore {
 public:
  explicit LockedStore(const std::filesystem::path& path) : store_(path) {}
  template <typename Use>
  auto with(Use&& use) -> decltype(use(std::declval<db::TrialStore&>())) {
    std::lock_guard lock(mutex_);
    return use(store_);
  }

 private:
  std::mutex mutex_;
  db::TrialStore store_;
};

}  // namespace pickcell::server

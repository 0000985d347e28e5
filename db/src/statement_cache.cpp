#include "statement_cache.hpp"

namespace pickcell::db {

std::unique_ptr<SQLite::Statement> StatementCache::take(const std::string& sql) {
  const auto kept = idle_.find(sql);
  if (kept != idle_.end() && !kept->second.empty()) {
    std::unique_ptr<SQLite::Statement> statement = std::move(kept->second.back());
    kept->second.pop_back();
    return statement;
  }
  return std::make_unique<SQLite::Statement>(db_, sql);
}

void StatementCache::keep(std::unique_ptr<SQLite::Statement> statement) noexcept {
  try {
    auto kept = idle_.find(statement->getQuery());
    if (kept == idle_.end()) {
      if (idle_.size() >= kMaxTexts) return;  // finalized here
      kept = idle_.try_emplace(statement->getQuery()).first;
    }
    if (kept->second.size() < kMaxCopies) kept->second.push_back(std::move(statement));
  } catch (...) {
    // Out of memory for the map: the statement is finalized instead of kept.
  }
}

std::size_t StatementCache::idle() const {
  std::size_t n = 0;
  for (const auto& [sql, copies] : idle_) n += copies.size();
  return n;
}

CachedStatement::~CachedStatement() {
  // A failed step leaves its error in reset's result, which was reported when
  // the step threw; what matters here is that the statement is idle again.
  statement_->tryReset();
  try {
    statement_->clearBindings();
  } catch (const SQLite::Exception&) {
    return;  // finalized, not kept
  }
  cache_.keep(std::move(statement_));
}

}  // namespace pickcell::db

// TrialStore: the recipe catalogue and cycle summaries.

#include <SQLiteCpp/Statement.h>
#include <SQLiteCpp/Transaction.h>

#include <nlohmann/json.hpp>

#include "pickcell/db/trial_store.hpp"
#include "sqlite_common.hpp"
#include "trial_store_guarded.hpp"

namespace pickcell::db {
namespace {

constexpr const char* kVersionColumns =
    "SELECT r.id, v.id, v.version, v.created_utc, v.json FROM recipe_versions v "
    "JOIN recipes r ON r.id = v.recipe_id ";

StoredRecipe read_version(SQLite::Statement& row) {
  StoredRecipe out;
  out.id = row.getColumn(0).getInt64();
  out.version_id = row.getColumn(1).getInt64();
  out.version = row.getColumn(2).getInt();
  out.created_utc = row.getColumn(3).getString();
  out.recipe = recipe_from_json(nlohmann::json::parse(row.getColumn(4).getString()));
  return out;
}

// The newest version of each recipe, among those the WHERE clause keeps.
std::string latest_versions(const std::string& where) {
  return std::string(kVersionColumns) + "WHERE r.deleted_utc IS NULL AND " + where +
         " AND v.version = (SELECT max(version) FROM recipe_versions WHERE recipe_id = r.id)"
         " ORDER BY r.name";
}

}  // namespace

std::vector<StoredRecipe> TrialStore::recipes() {
  SQLite::Statement query(db_, latest_versions("1"));
  std::vector<StoredRecipe> out;
  while (query.executeStep()) out.push_back(read_version(query));
  return out;
}

std::optional<StoredRecipe> TrialStore::recipe(std::int64_t id) {
  SQLite::Statement query(db_, latest_versions("r.id = ?"));
  query.bind(1, id);
  if (!query.executeStep()) return std::nullopt;
  return read_version(query);
}

std::optional<StoredRecipe> TrialStore::recipe_by_name(const std::string& name) {
  SQLite::Statement query(db_, latest_versions("r.name = ?"));
  query.bind(1, name);
  if (!query.executeStep()) return std::nullopt;
  return read_version(query);
}

std::vector<StoredRecipe> TrialStore::recipe_versions(std::int64_t id) {
  SQLite::Statement query(db_, std::string(kVersionColumns) + "WHERE r.id = ? ORDER BY v.version");
  query.bind(1, id);
  std::vector<StoredRecipe> out;
  while (query.executeStep()) out.push_back(read_version(query));
  return out;
}

bool TrialStore::delete_recipe(std::int64_t id) {
  return guarded("delete the recipe", [&] {
    SQLite::Statement update(
        db_, "UPDATE recipes SET deleted_utc = ? WHERE id = ? AND deleted_utc IS NULL");
    update.bind(1, utc_now());
    update.bind(2, id);
    return update.exec() == 1;
  });
}

std::optional<CycleInfo> TrialStore::cycle(std::int64_t id) {
  SQLite::Statement query(db_, R"sql(
    SELECT c.id, r.id, r.name, v.version, c.requested_trials, c.started_utc,
           coalesce(c.ended_utc, ''), coalesce(c.end_reason, ''),
           count(t.id) FILTER (WHERE t.state = 'running'),
           count(t.id) FILTER (WHERE t.state = 'completed'),
           count(t.id) FILTER (WHERE t.state = 'aborted'),
           count(t.id) FILTER (WHERE t.outcome = 'S'),
           count(t.id) FILTER (WHERE t.outcome = 'FL'),
           count(t.id) FILTER (WHERE t.outcome = 'FM'),
           count(t.id) FILTER (WHERE t.outcome = 'FML'),
           coalesce(c.end_detail, '')
    FROM cycles c
    JOIN recipe_versions v ON v.id = c.recipe_version_id
    JOIN recipes r ON r.id = v.recipe_id
    LEFT JOIN trials t ON t.cycle_id = c.id
    WHERE c.id = ? GROUP BY c.id)sql");
  query.bind(1, id);
  if (!query.executeStep()) return std::nullopt;
  CycleInfo out;
  out.id = query.getColumn(0).getInt64();
  out.recipe_id = query.getColumn(1).getInt64();
  out.recipe = query.getColumn(2).getString();
  out.recipe_version = query.getColumn(3).getInt();
  out.requested_trials = query.getColumn(4).getInt();
  out.started_utc = query.getColumn(5).getString();
  out.ended_utc = query.getColumn(6).getString();
  out.end_reason = query.getColumn(7).getString();
  out.running = query.getColumn(8).getInt64();
  out.completed = query.getColumn(9).getInt64();
  out.aborted = query.getColumn(10).getInt64();
  out.s = query.getColumn(11).getInt64();
  out.fl = query.getColumn(12).getInt64();
  out.fm = query.getColumn(13).getInt64();
  out.fml = query.getColumn(14).getInt64();
  out.end_detail = query.getColumn(15).getString();
  return out;
}

}  // namespace pickcell::db

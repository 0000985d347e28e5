// TrialStore: the recipe catalogue: recipes with immutable versions, hidden
// (not removed) when deleted.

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

std::int64_t TrialStore::save_recipe(const Recipe& recipe) {
  return guarded("save the recipe", [&] {
    validate(recipe);
    const std::string text = recipe_to_json(recipe).dump();
    SQLite::Transaction transaction(db_, SQLite::TransactionBehavior::IMMEDIATE);
    SQLite::Statement find(db_, "SELECT id FROM recipes WHERE name = ?");
    find.bind(1, recipe.name);
    std::int64_t recipe_id = 0;
    if (find.executeStep()) {
      recipe_id = find.getColumn(0).getInt64();
      SQLite::Statement restore(db_, "UPDATE recipes SET deleted_utc = NULL WHERE id = ?");
      restore.bind(1, recipe_id);
      restore.exec();
    } else {
      SQLite::Statement insert(db_, "INSERT INTO recipes (name, created_utc) VALUES (?, ?)");
      insert.bind(1, recipe.name);
      insert.bind(2, utc_now());
      insert.exec();
      recipe_id = db_.getLastInsertRowid();
    }
    SQLite::Statement latest(db_,
                             "SELECT id, version, json FROM recipe_versions WHERE recipe_id = ? "
                             "ORDER BY version DESC LIMIT 1");
    latest.bind(1, recipe_id);
    int version = 0;
    if (latest.executeStep()) {
      if (latest.getColumn(2).getString() == text) {
        const std::int64_t id = latest.getColumn(0).getInt64();
        transaction.commit();
        return id;
      }
      version = latest.getColumn(1).getInt();
    }
    SQLite::Statement insert(db_,
                             "INSERT INTO recipe_versions (recipe_id, version, json, created_utc) "
                             "VALUES (?, ?, ?, ?)");
    insert.bind(1, recipe_id);
    insert.bind(2, version + 1);
    insert.bind(3, text);
    insert.bind(4, utc_now());
    insert.exec();
    const std::int64_t id = db_.getLastInsertRowid();
    transaction.commit();
    return id;
  });
}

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

}  // namespace pickcell::db

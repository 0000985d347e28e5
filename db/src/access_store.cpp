#include "pickcell/db/access_store.hpp"

#include <SQLiteCpp/Statement.h>
#include <SQLiteCpp/Transaction.h>
#include <sodium.h>

#include <algorithm>
#include <array>

#include "access_schema.hpp"
#include "pickcell/core/errors.hpp"
#include "pickcell/db/trial_store.hpp"
#include "sqlite_common.hpp"

namespace pickcell::db {
namespace {

constexpr std::array<std::pair<Role, std::string_view>, 5> kRoles = {{
    {Role::kViewer, "viewer"},
    {Role::kOperator, "operator"},
    {Role::kEngineer, "engineer"},
    {Role::kAdmin, "admin"},
    {Role::kMes, "mes"},
}};

void init_sodium() {
  if (sodium_init() < 0) throw StateError("libsodium cannot be initialised");
}

std::string to_hex(const unsigned char* data, std::size_t size) {
  std::string hex(size * 2 + 1, '\0');
  sodium_bin2hex(hex.data(), hex.size(), data, size);
  hex.pop_back();
  return hex;
}

}  // namespace

std::string secret_hash(const std::string& secret) {
  std::array<unsigned char, crypto_hash_sha256_BYTES> digest{};
  crypto_hash_sha256(digest.data(), reinterpret_cast<const unsigned char*>(secret.data()),
                     secret.size());
  return to_hex(digest.data(), digest.size());
}

namespace {

User read_user(SQLite::Statement& row) {
  return User{row.getColumn(0).getInt64(),
              row.getColumn(1).getString(),
              role_from_string(row.getColumn(2).getString()),
              row.getColumn(3).getInt() != 0,
              row.getColumn(4).getString(),
              row.getColumn(5).getString()};
}

ApiToken read_token(SQLite::Statement& row) {
  return ApiToken{row.getColumn(0).getInt64(), row.getColumn(1).getString(),
                  role_from_string(row.getColumn(2).getString()), row.getColumn(3).getString(),
                  row.getColumn(4).getString()};
}

constexpr const char* kUserColumns =
    "SELECT id, name, role, locked, created_utc, changed_utc FROM users ";
constexpr const char* kTokenColumns =
    "SELECT id, name, role, created_utc, coalesce(revoked_utc, '') FROM api_tokens ";

SQLite::Database open_migrated(const std::filesystem::path& path) {
  { TrialStore migrate(path); }
  SQLite::Database db = open_database(path);
  ensure_access_schema(db);
  return db;
}

}  // namespace

std::string_view to_string(Role role) {
  for (const auto& [r, name] : kRoles)
    if (r == role) return name;
  return "viewer";
}

Role role_from_string(const std::string& text) {
  for (const auto& [r, name] : kRoles)
    if (name == text) return r;
  throw InvalidInput("role \"" + text + "\" is not one of viewer, operator, engineer, admin, mes",
                     "/role");
}

PasswordCost PasswordCost::interactive() {
  return {crypto_pwhash_OPSLIMIT_INTERACTIVE, crypto_pwhash_MEMLIMIT_INTERACTIVE};
}
PasswordCost PasswordCost::minimum() {
  return {crypto_pwhash_OPSLIMIT_MIN, crypto_pwhash_MEMLIMIT_MIN};
}

void validate_user_name(const std::string& name) {
  const bool ok = !name.empty() && name.size() <= 64 &&
                  std::all_of(name.begin(), name.end(), [](unsigned char c) {
                    return std::isalnum(c) || c == '_' || c == '.' || c == '-';
                  });
  if (!ok) {
    throw InvalidInput("user name \"" + name + "\" must be 1-64 letters, digits, '_', '.' or '-'",
                       "/username");
  }
}

void validate_password(const std::string& password) {
  if (password.size() < 8 || password.size() > 256)
    throw InvalidInput("a password must be 8 to 256 bytes long", "/password");
}

AccessStore::AccessStore(const std::filesystem::path& path, PasswordCost cost)
    : cost_(cost), db_(open_migrated(path)) {
  init_sodium();
}

std::string AccessStore::hash_password(const std::string& password) const {
  std::array<char, crypto_pwhash_STRBYTES> out{};
  if (crypto_pwhash_str(out.data(), password.data(), password.size(), cost_.ops, cost_.mem_bytes) !=
      0) {
    throw StateError("out of memory while hashing a password");
  }
  return out.data();
}

User AccessStore::add_user(const std::string& name, const std::string& password, Role role) {
  validate_user_name(name);
  validate_password(password);
  if (role == Role::kMes) throw InvalidInput("mes is a role for API tokens, not users", "/role");
  const std::string hash = hash_password(password);
  std::lock_guard lock(mutex_);
  SQLite::Statement insert(
      db_,
      "INSERT INTO users (name, role, password_hash, created_utc, changed_utc) "
      "VALUES (?, ?, ?, ?, ?) ON CONFLICT (name) DO NOTHING");
  const std::string now = utc_now();
  insert.bind(1, name);
  insert.bind(2, std::string(to_string(role)));
  insert.bind(3, hash);
  insert.bind(4, now);
  insert.bind(5, now);
  if (insert.exec() == 0) throw InvalidInput("user \"" + name + "\" already exists", "/username");
  ++generation_;
  return User{db_.getLastInsertRowid(), name, role, false, now, now};
}

namespace {

std::optional<User> find_user(SQLite::Database& db, const std::string& name) {
  SQLite::Statement query(db, std::string(kUserColumns) + "WHERE name = ?");
  query.bind(1, name);
  if (!query.executeStep()) return std::nullopt;
  return read_user(query);
}

/// Refuses a change that would leave no one able to administer the server:
/// `before` is an active admin who would stop being one, and no other is left.
/// Called inside the write transaction, so that the count cannot change under it.
void keep_an_active_admin(SQLite::Database& db, const User& before) {
  if (before.role != Role::kAdmin || before.locked) return;
  SQLite::Statement others(
      db, "SELECT count(*) FROM users WHERE role = 'admin' AND locked = 0 AND id <> ?");
  others.bind(1, before.id);
  others.executeStep();
  if (others.getColumn(0).getInt64() == 0) {
    throw StateError("\"" + before.name +
                     "\" is the last active admin; add or unlock another admin first");
  }
}

}  // namespace

User AccessStore::update_user(const std::string& name, const UserUpdate& update) {
  if (update.role == Role::kMes)
    throw InvalidInput("mes is a role for API tokens, not users", "/role");
  std::optional<std::string> hash;
  if (update.password) {
    validate_password(*update.password);
    hash = hash_password(*update.password);  // slow: before the lock
  }
  std::lock_guard lock(mutex_);
  SQLite::Transaction transaction(db_, SQLite::TransactionBehavior::IMMEDIATE);
  const auto before = find_user(db_, name);
  if (!before) throw NotFound("no user \"" + name + "\"");
  if (!update.role && !update.locked && !update.password) return *before;
  User after = *before;
  after.role = update.role.value_or(before->role);
  after.locked = update.locked.value_or(before->locked);
  if (after.role != Role::kAdmin || after.locked) keep_an_active_admin(db_, *before);
  after.changed_utc = utc_now();
  SQLite::Statement write(
      db_,
      "UPDATE users SET role = ?, locked = ?, "
      "password_hash = coalesce(?, password_hash), changed_utc = ? WHERE id = ?");
  write.bind(1, std::string(to_string(after.role)));
  write.bind(2, after.locked ? 1 : 0);
  if (hash) {
    write.bind(3, *hash);
  } else {
    write.bind(3);  // NULL: the hash stays
  }
  write.bind(4, after.changed_utc);
  write.bind(5, after.id);
  write.exec();
  if (hash) {
    // Whoever knew the old password may hold a session: a new password ends them.
    SQLite::Statement end_sessions(db_, "DELETE FROM sessions WHERE user_id = ?");
    end_sessions.bind(1, after.id);
    end_sessions.exec();
  }
  transaction.commit();
  ++generation_;
  return after;
}

void AccessStore::set_password(const std::string& name, const std::string& password) {
  update_user(name, UserUpdate{std::nullopt, std::nullopt, password});
}

void AccessStore::set_role(const std::string& name, Role role) {
  update_user(name, UserUpdate{role, std::nullopt, std::nullopt});
}

void AccessStore::set_locked(const std::string& name, bool locked) {
  update_user(name, UserUpdate{std::nullopt, locked, std::nullopt});
}

void AccessStore::remove_user(const std::string& name) {
  std::lock_guard lock(mutex_);
  SQLite::Transaction transaction(db_, SQLite::TransactionBehavior::IMMEDIATE);
  const auto before = find_user(db_, name);
  if (!before) throw NotFound("no user \"" + name + "\"");
  keep_an_active_admin(db_, *before);
  SQLite::Statement remove(db_, "DELETE FROM users WHERE id = ?");
  remove.bind(1, before->id);
  remove.exec();
  transaction.commit();
  ++generation_;
}

std::vector<User> AccessStore::users() {
  std::lock_guard lock(mutex_);
  SQLite::Statement query(db_, std::string(kUserColumns) + "ORDER BY name");
  std::vector<User> out;
  while (query.executeStep()) out.push_back(read_user(query));
  return out;
}

std::optional<User> AccessStore::user(const std::string& name) {
  std::lock_guard lock(mutex_);
  return find_user(db_, name);
}

std::optional<User> AccessStore::user(std::int64_t id) {
  std::lock_guard lock(mutex_);
  SQLite::Statement query(db_, std::string(kUserColumns) + "WHERE id = ?");
  query.bind(1, id);
  if (!query.executeStep()) return std::nullopt;
  return read_user(query);
}

std::size_t AccessStore::user_count() {
  std::lock_guard lock(mutex_);
  return static_cast<std::size_t>(db_.execAndGet("SELECT count(*) FROM users").getInt64());
}

std::optional<User> AccessStore::check_password(const std::string& name,
                                                const std::string& password) {
  std::string hash;
  std::optional<User> found;
  {
    std::lock_guard lock(mutex_);
    SQLite::Statement query(
        db_,
        "SELECT id, name, role, locked, created_utc, changed_utc, password_hash FROM users "
        "WHERE name = ?");
    query.bind(1, name);
    if (query.executeStep()) {
      found = read_user(query);
      hash = query.getColumn(6).getString();
    }
  }
  if (!found) {
    // Hash anyway, so that the time taken does not tell which names exist.
    hash_password(password);
    return std::nullopt;
  }
  const bool match = crypto_pwhash_str_verify(hash.c_str(), password.data(), password.size()) == 0;
  if (!match || found->locked) return std::nullopt;
  return found;
}

std::pair<ApiToken, std::string> AccessStore::create_token(const std::string& name, Role role) {
  validate_user_name(name);
  std::array<unsigned char, 32> random{};
  randombytes_buf(random.data(), random.size());
  const std::string secret = "pct_" + to_hex(random.data(), random.size());
  const std::string now = utc_now();
  std::lock_guard lock(mutex_);
  SQLite::Statement insert(db_,
                           "INSERT INTO api_tokens (name, role, token_hash, created_utc) "
                           "VALUES (?, ?, ?, ?) ON CONFLICT (name) DO NOTHING");
  insert.bind(1, name);
  insert.bind(2, std::string(to_string(role)));
  insert.bind(3, secret_hash(secret));
  insert.bind(4, now);
  if (insert.exec() == 0) throw InvalidInput("token \"" + name + "\" already exists", "/name");
  ++generation_;
  return {ApiToken{db_.getLastInsertRowid(), name, role, now, ""}, secret};
}

std::vector<ApiToken> AccessStore::tokens() {
  std::lock_guard lock(mutex_);
  SQLite::Statement query(db_, std::string(kTokenColumns) + "ORDER BY name");
  std::vector<ApiToken> out;
  while (query.executeStep()) out.push_back(read_token(query));
  return out;
}

void AccessStore::revoke_token(const std::string& name) {
  std::lock_guard lock(mutex_);
  SQLite::Statement update(
      db_, "UPDATE api_tokens SET revoked_utc = ? WHERE name = ? AND revoked_utc IS NULL");
  update.bind(1, utc_now());
  update.bind(2, name);
  if (update.exec() == 0) throw NotFound("no valid token \"" + name + "\"");
  ++generation_;
}

std::optional<ApiToken> AccessStore::token_for_secret(const std::string& secret) {
  return token_for_hash(secret_hash(secret));
}

std::optional<ApiToken> AccessStore::token_for_hash(const std::string& hash) {
  std::lock_guard lock(mutex_);
  SQLite::Statement query(
      db_, std::string(kTokenColumns) + "WHERE token_hash = ? AND revoked_utc IS NULL");
  query.bind(1, hash);
  if (!query.executeStep()) return std::nullopt;
  return read_token(query);
}

void AccessStore::add_session(const std::string& secret, std::int64_t user_id,
                              const std::string& csrf, double expires_unix_s) {
  std::lock_guard lock(mutex_);
  SQLite::Statement insert(db_,
                           "INSERT INTO sessions (secret_hash, user_id, csrf, created_utc, "
                           "expires_unix_s) VALUES (?, ?, ?, ?, ?)");
  insert.bind(1, secret_hash(secret));
  insert.bind(2, user_id);
  insert.bind(3, csrf);
  insert.bind(4, utc_now());
  insert.bind(5, expires_unix_s);
  insert.exec();
}

std::optional<StoredSession> AccessStore::session_for_secret(const std::string& secret,
                                                             double now_unix_s) {
  return session_for_hash(secret_hash(secret), now_unix_s);
}

std::optional<StoredSession> AccessStore::session_for_hash(const std::string& hash,
                                                           double now_unix_s) {
  std::lock_guard lock(mutex_);
  SQLite::Statement query(db_,
                          "SELECT user_id, csrf, expires_unix_s FROM sessions "
                          "WHERE secret_hash = ? AND expires_unix_s > ?");
  query.bind(1, hash);
  query.bind(2, now_unix_s);
  if (!query.executeStep()) return std::nullopt;
  return StoredSession{query.getColumn(0).getInt64(), query.getColumn(1).getString(),
                       query.getColumn(2).getDouble()};
}

void AccessStore::remove_session(const std::string& secret) {
  std::lock_guard lock(mutex_);
  SQLite::Statement remove(db_, "DELETE FROM sessions WHERE secret_hash = ?");
  remove.bind(1, secret_hash(secret));
  remove.exec();
}

std::size_t AccessStore::remove_expired_sessions(double now_unix_s) {
  std::lock_guard lock(mutex_);
  SQLite::Statement remove(db_, "DELETE FROM sessions WHERE expires_unix_s <= ?");
  remove.bind(1, now_unix_s);
  return static_cast<std::size_t>(remove.exec());
}

void AccessStore::audit(const AuditEntry& entry) {
  std::lock_guard lock(mutex_);
  SQLite::Statement insert(db_,
                           "INSERT INTO audit (at_utc, actor, action, target, remote, result) "
                           "VALUES (?, ?, ?, ?, ?, ?)");
  insert.bind(1, entry.at_utc.empty() ? utc_now() : entry.at_utc);
  insert.bind(2, entry.actor);
  insert.bind(3, entry.action);
  insert.bind(4, entry.target);
  insert.bind(5, entry.remote);
  insert.bind(6, entry.result);
  insert.exec();
}

std::vector<AuditEntry> AccessStore::audit_log(std::optional<std::int64_t> before_id, int limit) {
  std::lock_guard lock(mutex_);
  SQLite::Statement query(db_,
                          "SELECT id, at_utc, actor, action, target, remote, result FROM audit "
                          "WHERE id < ? ORDER BY id DESC LIMIT ?");
  query.bind(1, before_id.value_or(std::numeric_limits<std::int64_t>::max()));
  query.bind(2, limit);
  std::vector<AuditEntry> out;
  while (query.executeStep()) {
    out.push_back({query.getColumn(0).getInt64(), query.getColumn(1).getString(),
                   query.getColumn(2).getString(), query.getColumn(3).getString(),
                   query.getColumn(4).getString(), query.getColumn(5).getString(),
                   query.getColumn(6).getString()});
  }
  return out;
}

}  // namespace pickcell::db

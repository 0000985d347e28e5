#pragma once
// Who may use the server: users with Argon2id password hashes, API tokens kept
// only as hashes, browser sessions (also as hashes), and the audit log of every
// change and failed login. Lives in the trial database file (schema version 4
// and on; sessions from version 6).

#include <SQLiteCpp/Database.h>

#include <atomic>
#include <cstdint>
#include <filesystem>
#include <mutex>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace pickcell::db {

/// What a user or token may do; see the server's route table for the rights.
enum class Role { kViewer, kOperator, kEngineer, kAdmin, kMes };
std::string_view to_string(Role role);
Role role_from_string(const std::string& text);  ///< throws InvalidInput

/// A user account (never its password).
struct User {
  std::int64_t id = 0;
  std::string name;
  Role role = Role::kViewer;
  bool locked = false;
  std::string created_utc;
  std::string changed_utc;  ///< last change of password, role or lock
};

/// An API token (never its secret).
struct ApiToken {
  std::int64_t id = 0;
  std::string name;
  Role role = Role::kMes;
  std::string created_utc;
  std::string revoked_utc;  ///< empty while valid
};

/// One line of the audit log.
struct AuditEntry {
  std::int64_t id = 0;
  std::string at_utc;
  std::string actor;   ///< user or token name, or the name a failed login gave
  std::string action;  ///< "POST /api/v1/cycles", "login", "user add", ...
  std::string target;
  std::string remote;  ///< client address, or "cli"
  std::string result;  ///< "ok", or the HTTP status and reason
};

/// A browser session as stored (never its secret, the cookie's value).
struct StoredSession {
  std::int64_t user_id = 0;
  std::string csrf;
  double expires_unix_s = 0.0;  ///< wall clock, so that it means the same after a restart
};

/// What one user update changes; each field left empty stays as it is.
struct UserUpdate {
  std::optional<Role> role;
  std::optional<bool> locked;
  std::optional<std::string> password;
};

/// The cost of hashing a password (libsodium's crypto_pwhash limits).
struct PasswordCost {
  unsigned long long ops;
  std::size_t mem_bytes;
  /// libsodium's interactive limits (about 0.1 s and 64 MiB): for real users.
  static PasswordCost interactive();
  /// The minimum limits: for tests that create many users.
  static PasswordCost minimum();
};

/// Users, tokens and the audit log. Thread-safe: every call takes the store's
/// lock, but never while a password is hashed or checked.
class AccessStore {
 public:
  /// Opens the file (migrating it like TrialStore does).
  explicit AccessStore(const std::filesystem::path& path,
                       PasswordCost cost = PasswordCost::interactive());

  /// Throws InvalidInput for a bad name, a short password or a taken name.
  User add_user(const std::string& name, const std::string& password, Role role);
  /// Applies every change of `update` in one transaction: all or nothing.
  /// Throws NotFound for an unknown user, InvalidInput for a bad password or
  /// role, and StateError when it would leave no active (unlocked) admin.
  /// A new password ends the user's sessions.
  User update_user(const std::string& name, const UserUpdate& update);
  /// One-field updates (as update_user).
  void set_password(const std::string& name, const std::string& password);
  void set_role(const std::string& name, Role role);
  void set_locked(const std::string& name, bool locked);
  /// Throws NotFound for an unknown user, StateError for the last active admin.
  void remove_user(const std::string& name);
  std::vector<User> users();
  std::optional<User> user(const std::string& name);
  std::optional<User> user(std::int64_t id);
  std::size_t user_count();
  /// The user, if the password is theirs and they are not locked.
  std::optional<User> check_password(const std::string& name, const std::string& password);

  /// A new token; the secret is returned once and only its hash is kept.
  std::pair<ApiToken, std::string> create_token(const std::string& name, Role role);
  std::vector<ApiToken> tokens();
  /// Revokes by name; throws NotFound for an unknown or already revoked token.
  void revoke_token(const std::string& name);
  /// The valid token whose secret this is.
  std::optional<ApiToken> token_for_secret(const std::string& secret);
  /// The same by the secret's hash (secret_hash), for re-checking a
  /// credential whose secret is no longer at hand.
  std::optional<ApiToken> token_for_hash(const std::string& hash);

  /// Browser sessions, kept as a hash of their secret. A session ends when it
  /// expires, at logout, or with its user (removed, or a new password set).
  void add_session(const std::string& secret, std::int64_t user_id, const std::string& csrf,
                   double expires_unix_s);
  /// The session whose secret this is, unless it expired by `now_unix_s`.
  std::optional<StoredSession> session_for_secret(const std::string& secret, double now_unix_s);
  /// The same by the secret's hash (secret_hash).
  std::optional<StoredSession> session_for_hash(const std::string& hash, double now_unix_s);
  void remove_session(const std::string& secret);
  /// Forgets the sessions expired by `now_unix_s`; returns how many.
  std::size_t remove_expired_sessions(double now_unix_s);

  /// Changes with every change to users or tokens made through this store,
  /// so that callers may cache what they read until it moves.
  std::uint64_t generation() const { return generation_.load(); }

  void audit(const AuditEntry& entry);
  /// Newest first, before the id the previous page ended at.
  std::vector<AuditEntry> audit_log(std::optional<std::int64_t> before_id, int limit);

 private:
  std::string hash_password(const std::string& password) const;
  PasswordCost cost_;
  std::atomic<std::uint64_t> generation_{0};
  std::mutex mutex_;
  SQLite::Database db_;
};

/// How tokens and sessions are kept: the SHA-256 of the secret, as hex.
std::string secret_hash(const std::string& secret);

/// Checks a user name (1-64 of [A-Za-z0-9_.-]) and password (8-256 bytes);
/// throws InvalidInput naming the field.
void validate_user_name(const std::string& name);
void validate_password(const std::string& password);

}  // namespace pickcell::db

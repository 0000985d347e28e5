#pragma once
// Who is asking: browser sessions (an HttpOnly, SameSite=Strict cookie plus a
// CSRF token for mutating requests) and API tokens (Authorization: Bearer, or
// the stream's ?token=). A session's secret is accepted only as the cookie:
// sent as a Bearer token it would skip the CSRF check, and a script that got
// hold of it could act without the cookie. Sessions are stored (as hashes) in
// the access store, so that they outlive a restart of the server.
// A credential's principal is cached for at most a second, and only until any
// user or token changes through the server: a user locked, deleted or whose
// token is revoked over the API loses access at the next request; one changed
// by the CLI (another process) within a second.

#include <chrono>
#include <map>
#include <mutex>
#include <optional>
#include <string>

#include "pickcell/db/access_store.hpp"
#include "pickcell/server/auth/login_limiter.hpp"
#include "pickcell/server/auth/rights.hpp"
#include "pickcell/server/http/http_types.hpp"

namespace pickcell::server {

inline constexpr const char* kSessionCookie = "pickcell_session";
inline constexpr const char* kCsrfHeader = "X-CSRF-Token";

/// A new browser session.
struct NewSession {
  std::string id;    ///< the cookie's value, and only that: never shown to script
  std::string csrf;  ///< to be sent back in X-CSRF-Token
  db::User user;
};

class Authenticator {
 public:
  /// `login_failures` is LoginLimits::failures_per_name; an address may fail
  /// four times as often (at least 20 a minute) over all names.
  Authenticator(db::AccessStore& access, double session_ttl_s, int login_failures);

  /// Checks the password; throws ApiError 401 (wrong or locked) or 429 (too
  /// many failures). The dispatcher audits both.
  NewSession login(const std::string& name, const std::string& password, const std::string& remote);
  void logout(const std::string& session_id);
  /// The principal of a request (session cookie, or API token as Bearer), if any.
  std::optional<Principal> authenticate(const Request& request);
  /// The API token's principal from a raw secret (the stream's ?token=); a
  /// session's secret is refused here.
  std::optional<Principal> authenticate_secret(const std::string& secret);
  /// Checks a principal's credential again, from the store and not the cache
  /// (an open stream's, say): why it no longer holds (locked, removed,
  /// revoked, logged out, expired), or nothing while it does.
  std::optional<std::string> why_not_valid(const Principal& principal);
  /// The session cookie of a request, if it has one.
  static std::optional<std::string> session_cookie(const Request& request);
  /// The secret after "Authorization: Bearer ", if the request has one.
  static std::optional<std::string> bearer_secret(const Request& request);

 private:
  std::optional<Principal> from_session(const std::string& id);
  std::optional<Principal> from_token(const std::string& secret);
  std::optional<Principal> cached(const std::string& key);
  void remember(const std::string& key, const std::optional<Principal>& principal);
  struct Remembered {
    std::optional<Principal> principal;
    std::uint64_t generation;
    std::chrono::steady_clock::time_point until;
  };

  db::AccessStore& access_;
  std::chrono::duration<double> ttl_;
  LoginLimiter limiter_;
  std::mutex cache_mutex_;
  std::map<std::string, Remembered> cache_;
};

/// 32 random bytes as hex (libsodium).
std::string random_hex_token();

}  // namespace pickcell::server

#include "pickcell/server/auth/authenticator.hpp"

#include <sodium.h>

#include <algorithm>
#include <array>

#include "pickcell/server/http/problem.hpp"

namespace pickcell::server {
namespace {

/// Wall-clock seconds: stored session expiries must mean the same after a restart.
double unix_now_s() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

}  // namespace

std::string random_hex_token() {
  std::array<unsigned char, 32> bytes{};
  randombytes_buf(bytes.data(), bytes.size());
  std::array<char, 65> hex{};
  sodium_bin2hex(hex.data(), hex.size(), bytes.data(), bytes.size());
  return hex.data();
}

Authenticator::Authenticator(db::AccessStore& access, double session_ttl_s, int login_failures)
    : access_(access),
      ttl_(session_ttl_s),
      limiter_(LoginLimits{login_failures, std::max(20, 4 * login_failures)}) {}

NewSession Authenticator::login(const std::string& name, const std::string& password,
                                const std::string& remote) {
  if (const auto wait = limiter_.retry_after_s(name, remote)) {
    throw ApiError(http::status::too_many_requests,
                   "too many failed logins; try again in " + std::to_string(*wait) + " s")
        .with_header("Retry-After", std::to_string(*wait));
  }
  const auto user = access_.check_password(name, password);
  if (!user) {
    limiter_.record_failure(name, remote);
    throw ApiError(http::status::unauthorized,
                   "wrong user name or password, or the user is locked");
  }
  limiter_.record_success(name, remote);
  NewSession session{random_hex_token(), random_hex_token(), *user};
  const double now_s = unix_now_s();
  // Expired sessions are swept at each login, so that the table stays small.
  access_.remove_expired_sessions(now_s);
  access_.add_session(session.id, user->id, session.csrf, now_s + ttl_.count());
  return session;
}

void Authenticator::logout(const std::string& session_id) {
  access_.remove_session(session_id);
  std::lock_guard lock(cache_mutex_);
  cache_.clear();
}

namespace {
constexpr auto kRememberFor = std::chrono::seconds(1);
constexpr std::size_t kRememberAtMost = 4096;
}  // namespace

std::optional<Principal> Authenticator::cached(const std::string& key) {
  std::lock_guard lock(cache_mutex_);
  const auto it = cache_.find(key);
  if (it == cache_.end()) return std::nullopt;
  if (it->second.generation != access_.generation() ||
      it->second.until <= std::chrono::steady_clock::now()) {
    cache_.erase(it);
    return std::nullopt;
  }
  return it->second.principal;
}

void Authenticator::remember(const std::string& key, const std::optional<Principal>& principal) {
  // Only valid credentials are kept: guesses must not fill the cache.
  if (!principal) return;
  std::lock_guard lock(cache_mutex_);
  if (cache_.size() >= kRememberAtMost) cache_.clear();
  cache_[key] = {principal, access_.generation(), std::chrono::steady_clock::now() + kRememberFor};
}

std::optional<Principal> Authenticator::from_session(const std::string& id) {
  const std::string hash = db::secret_hash(id);
  const auto session = access_.session_for_hash(hash, unix_now_s());
  if (!session) return std::nullopt;
  const auto user = access_.user(session->user_id);
  if (!user || user->locked) return std::nullopt;
  return Principal{user->name, user->role, Principal::Via::kSession, session->csrf, hash};
}

std::optional<Principal> Authenticator::from_token(const std::string& secret) {
  const std::string hash = db::secret_hash(secret);
  const auto token = access_.token_for_hash(hash);
  if (!token) return std::nullopt;
  return Principal{token->name, token->role, Principal::Via::kToken, "", hash};
}

std::optional<Principal> Authenticator::authenticate_secret(const std::string& secret) {
  // Only API tokens: a session's secret outside its cookie is refused.
  if (secret.empty()) return std::nullopt;
  return from_token(secret);
}

std::optional<std::string> Authenticator::why_not_valid(const Principal& principal) {
  if (principal.credential_hash.empty()) return "no credential";
  if (principal.via == Principal::Via::kToken) {
    if (!access_.token_for_hash(principal.credential_hash)) return "the token was revoked";
    return std::nullopt;
  }
  // Read with any expiry, so that an expired session is told apart.
  const auto session = access_.session_for_hash(principal.credential_hash, 0.0);
  if (!session) return "the session has ended";
  if (session->expires_unix_s <= unix_now_s()) return "the session has expired";
  const auto user = access_.user(session->user_id);
  if (!user) return "the user was removed";
  if (user->locked) return "the user is locked";
  return std::nullopt;
}

std::optional<std::string> Authenticator::session_cookie(const Request& request) {
  const auto header = request.find(http::field::cookie);
  if (header == request.end()) return std::nullopt;
  const std::string_view cookies = header->value();
  const std::string key = std::string(kSessionCookie) + "=";
  std::size_t pos = 0;
  while (pos < cookies.size()) {
    while (pos < cookies.size() && (cookies[pos] == ' ' || cookies[pos] == ';')) ++pos;
    const std::size_t end = std::min(cookies.find(';', pos), cookies.size());
    const std::string_view item = cookies.substr(pos, end - pos);
    if (item.substr(0, key.size()) == key) return std::string(item.substr(key.size()));
    pos = end;
  }
  return std::nullopt;
}

std::optional<std::string> Authenticator::bearer_secret(const Request& request) {
  const auto header = request.find(http::field::authorization);
  if (header == request.end()) return std::nullopt;
  const std::string_view value = header->value();
  constexpr std::string_view kBearer = "Bearer ";
  if (value.substr(0, kBearer.size()) != kBearer) return std::nullopt;
  return std::string(value.substr(kBearer.size()));
}

std::optional<Principal> Authenticator::authenticate(const Request& request) {
  std::string key;
  if (request.find(http::field::authorization) != request.end()) {
    const auto secret = bearer_secret(request);
    if (!secret) return std::nullopt;  // some other scheme: not ours
    key = "b:" + *secret;
  } else if (const auto cookie = session_cookie(request)) {
    key = "c:" + *cookie;
  } else {
    return std::nullopt;
  }
  if (auto principal = cached(key)) return principal;
  const std::string credential = key.substr(2);
  auto principal = key[0] == 'b' ? authenticate_secret(credential) : from_session(credential);
  remember(key, principal);
  return principal;
}

}  // namespace pickcell::server

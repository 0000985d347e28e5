#include "pickcell/server/auth/login_limiter.hpp"

#include <cmath>

namespace pickcell::server {
namespace {
constexpr auto kWindow = std::chrono::seconds(60);
}

std::optional<int> LoginLimiter::check(std::deque<Clock::time_point>& failures,
                                       Clock::time_point now) const {
  while (!failures.empty() && now - failures.front() >= kWindow) failures.pop_front();
  if (static_cast<int>(failures.size()) < limit_) return std::nullopt;
  const auto wait = kWindow - (now - failures.front());
  return std::max(1, static_cast<int>(std::ceil(std::chrono::duration<double>(wait).count())));
}

std::optional<int> LoginLimiter::retry_after_s(const std::string& user, const std::string& remote,
                                               Clock::time_point now) {
  std::lock_guard lock(mutex_);
  const auto by_user = check(by_key_["u:" + user], now);
  const auto by_remote = check(by_key_["a:" + remote], now);
  if (by_user && by_remote) return std::max(*by_user, *by_remote);
  return by_user ? by_user : by_remote;
}

void LoginLimiter::record_failure(const std::string& user, const std::string& remote,
                                  Clock::time_point now) {
  std::lock_guard lock(mutex_);
  by_key_["u:" + user].push_back(now);
  by_key_["a:" + remote].push_back(now);
  // Forget keys with nothing left in the window, so that the map stays small.
  for (auto it = by_key_.begin(); it != by_key_.end();) {
    while (!it->second.empty() && now - it->second.front() >= kWindow) it->second.pop_front();
    it = it->second.empty() ? by_key_.erase(it) : std::next(it);
  }
}

void LoginLimiter::record_success(const std::string& user) {
  std::lock_guard lock(mutex_);
  by_key_.erase("u:" + user);
}

}  // namespace pickcell::server

#include "pickcell/server/auth/login_limiter.hpp"

#include <algorithm>
#include <cmath>

namespace pickcell::server {
namespace {

constexpr auto kAddressWindow = std::chrono::seconds(60);

int whole_seconds(LoginLimiter::Clock::duration wait) {
  return std::max(1, static_cast<int>(std::ceil(std::chrono::duration<double>(wait).count())));
}

/// Removes the entry whose `stale_at` is earliest (a map over its bound).
template <typename Map, typename StaleAt>
void drop_stalest(Map& map, StaleAt stale_at) {
  if (map.empty()) return;
  auto oldest = map.begin();
  for (auto it = map.begin(); it != map.end(); ++it)
    if (stale_at(it->second) < stale_at(oldest->second)) oldest = it;
  map.erase(oldest);
}

}  // namespace

void LoginLimiter::prune_address(std::deque<Clock::time_point>& failures,
                                 Clock::time_point now) const {
  while (!failures.empty() && now - failures.front() >= kAddressWindow) failures.pop_front();
}

std::optional<int> LoginLimiter::retry_after_s(const std::string& user, const std::string& remote,
                                               Clock::time_point now) {
  std::lock_guard lock(mutex_);
  std::optional<int> wait;
  if (const auto pair = by_pair_.find({user, remote});
      pair != by_pair_.end() && pair->second.locked_until > now) {
    wait = whole_seconds(pair->second.locked_until - now);
  }
  if (const auto address = by_address_.find(remote); address != by_address_.end()) {
    auto& failures = address->second;
    prune_address(failures, now);
    if (static_cast<int>(failures.size()) >= limits_.failures_per_address) {
      const int by_address = whole_seconds(kAddressWindow - (now - failures.front()));
      wait = std::max(wait.value_or(0), by_address);
    }
  }
  return wait;
}

void LoginLimiter::record_failure(const std::string& user, const std::string& remote,
                                  Clock::time_point now) {
  std::lock_guard lock(mutex_);
  forget_quiet(now);
  Streak& streak = by_pair_[{user, remote}];
  ++streak.failures;
  streak.last_failure = now;
  const int past_limit = streak.failures - limits_.failures_per_name;
  if (past_limit >= 0) {
    // 2^past_limit times the first lockout, without overflowing on a long streak.
    const double factor = std::exp2(std::min(past_limit, 30));
    const auto lockout = std::min<Clock::duration>(
        std::chrono::duration_cast<Clock::duration>(limits_.first_lockout * factor),
        limits_.longest_lockout);
    streak.locked_until = now + lockout;
  }
  auto& failures = by_address_[remote];
  prune_address(failures, now);
  failures.push_back(now);
  // Bounded: the map of pairs grows at most failures_per_address a minute per
  // address, but addresses may be many.
  while (by_pair_.size() > limits_.max_entries)
    drop_stalest(by_pair_, [](const Streak& s) { return s.last_failure; });
  while (by_address_.size() > limits_.max_entries)
    drop_stalest(by_address_, [](const auto& f) { return f.back(); });
}

void LoginLimiter::forget_quiet(Clock::time_point now) {
  for (auto it = by_pair_.begin(); it != by_pair_.end();) {
    // Quiet: no lockout, and none for a longest lockout since the last
    // failure or lockout ended (so that waiting out a lockout does not reset
    // the doubling).
    const Streak& s = it->second;
    const bool quiet = s.locked_until <= now &&
                       now - std::max(s.last_failure, s.locked_until) >= limits_.longest_lockout;
    it = quiet ? by_pair_.erase(it) : std::next(it);
  }
  for (auto it = by_address_.begin(); it != by_address_.end();) {
    prune_address(it->second, now);
    it = it->second.empty() ? by_address_.erase(it) : std::next(it);
  }
}

void LoginLimiter::record_success(const std::string& user, const std::string& remote) {
  std::lock_guard lock(mutex_);
  by_pair_.erase({user, remote});
}

std::size_t LoginLimiter::entries() const {
  std::lock_guard lock(mutex_);
  return by_pair_.size() + by_address_.size();
}

}  // namespace pickcell::server

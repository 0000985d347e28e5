#pragma once
// Failed logins are counted two ways, so that guessing is slow but a stranger
// cannot lock anyone else out:
// - per (user name, client address): past `failures_per_name` failures in a
//   row, that pair is refused for `first_lockout`, doubling with each further
//   failure up to `longest_lockout`. Only this pair waits: the same name from
//   another address logs in as usual. A success, or `longest_lockout` without
//   a failure once the lockout is over, starts the count again.
// - per client address over every name: past `failures_per_address` failures
//   within a minute, the address is refused until the oldest ages out.
// The state is bounded: quiet entries are forgotten, and past `max_entries`
// the stalest go first.

#include <chrono>
#include <cstddef>
#include <deque>
#include <map>
#include <mutex>
#include <optional>
#include <string>
#include <utility>

namespace pickcell::server {

/// The limits of a LoginLimiter.
struct LoginLimits {
  int failures_per_name = 5;      ///< per (name, address), before the first lockout
  int failures_per_address = 20;  ///< per address and minute, over all names
  std::chrono::seconds first_lockout{30};
  std::chrono::seconds longest_lockout{15 * 60};
  std::size_t max_entries = 10000;  ///< pairs and addresses remembered, each
};

class LoginLimiter {
 public:
  using Clock = std::chrono::steady_clock;
  explicit LoginLimiter(LoginLimits limits) : limits_(limits) {}
  /// Seconds to wait, if this name from this address is refused now.
  std::optional<int> retry_after_s(const std::string& user, const std::string& remote,
                                   Clock::time_point now = Clock::now());
  void record_failure(const std::string& user, const std::string& remote,
                      Clock::time_point now = Clock::now());
  /// Forgets the pair's failures (not the address's: one account known to an
  /// attacker must not reset its guessing at others).
  void record_success(const std::string& user, const std::string& remote);
  /// How many pairs and addresses are remembered (to check the bound).
  std::size_t entries() const;

 private:
  struct Streak {
    int failures = 0;
    Clock::time_point last_failure;
    Clock::time_point locked_until;
  };
  using Pair = std::pair<std::string, std::string>;
  void forget_quiet(Clock::time_point now);
  void prune_address(std::deque<Clock::time_point>& failures, Clock::time_point now) const;

  LoginLimits limits_;
  mutable std::mutex mutex_;
  std::map<Pair, Streak> by_pair_;
  std::map<std::string, std::deque<Clock::time_point>> by_address_;
};

}  // namespace pickcell::server

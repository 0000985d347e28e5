#pragma once
// Counts failed logins per user name and per client address over a sliding
// minute; past the limit, logins from either are refused (429) until the
// oldest failure ages out.

#include <chrono>
#include <deque>
#include <map>
#include <mutex>
#include <optional>
#include <string>

namespace pickcell::server {

class LoginLimiter {
 public:
  using Clock = std::chrono::steady_clock;
  explicit LoginLimiter(int failures_per_minute) : limit_(failures_per_minute) {}
  /// Seconds to wait, if either key is over the limit now.
  std::optional<int> retry_after_s(const std::string& user, const std::string& remote,
                                   Clock::time_point now = Clock::now());
  void record_failure(const std::string& user, const std::string& remote,
                      Clock::time_point now = Clock::now());
  void record_success(const std::string& user);

 private:
  std::optional<int> check(std::deque<Clock::time_point>& failures, Clock::time_point now) const;
  int limit_;
  std::mutex mutex_;
  std::map<std::string, std::deque<Clock::time_point>> by_key_;
};

}  // namespace pickcell::server

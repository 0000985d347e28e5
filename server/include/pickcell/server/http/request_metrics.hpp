#pragma once
// Request counters for /metrics: by method and status, with total duration.

#include <map>
#include <mutex>
#include <string>
#include <utility>

namespace pickcell::server {

class RequestMetrics {
 public:
  void record(const std::string& method, int status, double seconds) {
    std::lock_guard lock(mutex_);
    auto& entry = by_method_status_[{method, status}];
    ++entry.first;
    entry.second += seconds;
  }
  /// (method, status) → (count, seconds).
  std::map<std::pair<std::string, int>, std::pair<long, double>> snapshot() const {
    std::lock_guard lock(mutex_);
    return by_method_status_;
  }

 private:
  mutable std::mutex mutex_;
  std::map<std::pair<std::string, int>, std::pair<long, double>> by_method_status_;
};

}  // namespace pickcell::server

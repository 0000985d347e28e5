#pragma once
// A latency summary for /metrics: count and sum since start, and quantiles over
// the most recent samples (a Prometheus "summary").

#include <cstddef>
#include <mutex>
#include <optional>
#include <ostream>
#include <string_view>
#include <vector>

namespace pickcell::server {

/// Durations (seconds) recorded from one thread and read from others. Quantiles
/// are exact over a window of the last `window` samples, so that they follow the
/// cell as it runs now rather than since the server started; count and sum cover
/// every sample, as Prometheus expects of a summary.
class LatencySummary {
 public:
  explicit LatencySummary(std::size_t window = 1024);

  /// Adds one duration. Negative or non-finite values are not durations: ignored.
  void record(double seconds);

  struct Snapshot {
    long count = 0;
    double sum_s = 0.0;
    std::size_t window_count = 0;  ///< samples the quantiles are taken over
    std::optional<double> p50_s;   ///< empty until there is a sample
    std::optional<double> p99_s;
  };
  Snapshot snapshot() const;

 private:
  mutable std::mutex mutex_;
  std::vector<double> window_;  ///< ring buffer, oldest overwritten
  std::size_t capacity_;
  std::size_t next_ = 0;
  long count_ = 0;
  double sum_s_ = 0.0;
};

/// The nearest-rank quantile `q` (0 < q <= 1) of `values`: the smallest value
/// with at least q·n of the values at or below it. Empty for no values.
std::optional<double> nearest_rank_quantile(std::vector<double> values, double q);

/// Writes `snapshot` as a Prometheus text-format summary named `name`: HELP and
/// TYPE lines, quantile 0.5 and 0.99 (NaN before the first sample), _sum, _count.
void write_prometheus_summary(std::ostream& out, std::string_view name, std::string_view help,
                              const LatencySummary::Snapshot& snapshot);

}  // namespace pickcell::server

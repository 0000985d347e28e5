#include "pickcell/server/cell/latency_summary.hpp"

#include <algorithm>
#include <cmath>
#include <utility>

namespace pickcell::server {

LatencySummary::LatencySummary(std::size_t window) : capacity_(std::max<std::size_t>(window, 1)) {
  window_.reserve(capacity_);
}

void LatencySummary::record(double seconds) {
  if (!std::isfinite(seconds) || seconds < 0.0) return;
  std::lock_guard lock(mutex_);
  if (window_.size() < capacity_) {
    window_.push_back(seconds);
  } else {
    window_[next_] = seconds;
  }
  next_ = (next_ + 1) % capacity_;
  ++count_;
  sum_s_ += seconds;
}

LatencySummary::Snapshot LatencySummary::snapshot() const {
  std::vector<double> values;
  Snapshot s;
  {
    std::lock_guard lock(mutex_);
    values = window_;
    s.count = count_;
    s.sum_s = sum_s_;
  }
  // The quantiles are taken outside the lock: the cell thread never waits on a scrape.
  s.window_count = values.size();
  s.p50_s = nearest_rank_quantile(values, 0.50);
  s.p99_s = nearest_rank_quantile(values, 0.99);
  return s;
}

std::optional<double> nearest_rank_quantile(std::vector<double> values, double q) {
  if (values.empty()) return std::nullopt;
  std::sort(values.begin(), values.end());
  const double rank = std::ceil(std::clamp(q, 0.0, 1.0) * static_cast<double>(values.size()));
  const std::size_t index = rank < 1.0 ? 0 : static_cast<std::size_t>(rank) - 1;
  return values[std::min(index, values.size() - 1)];
}

void write_prometheus_summary(std::ostream& out, std::string_view name, std::string_view help,
                              const LatencySummary::Snapshot& snapshot) {
  out << "# HELP " << name << ' ' << help << "\n"
      << "# TYPE " << name << " summary\n";
  for (const auto& [label, value] : {std::pair{"0.5", snapshot.p50_s}, {"0.99", snapshot.p99_s}}) {
    out << name << "{quantile=\"" << label << "\"} ";
    if (value) {
      out << *value;
    } else {
      out << "NaN";
    }
    out << "\n";
  }
  out << name << "_sum " << snapshot.sum_s << "\n" << name << "_count " << snapshot.count << "\n";
}

}  // namespace pickcell::server

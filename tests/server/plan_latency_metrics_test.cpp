// The plan latency summary behind /metrics: its quantiles, its window, its
// Prometheus text, and that a live cell feeds it one plan time per trial.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <sstream>
#include <thread>

#include "pickcell/server/cell/latency_summary.hpp"
#include "server_fixture.hpp"

namespace pickcell {
namespace {

using server::LatencySummary;
using server::nearest_rank_quantile;
using test::http::verb;
using ::testing::HasSubstr;

TEST(LatencySummary, NearestRankQuantiles) {
  std::vector<double> hundred;
  for (int i = 100; i >= 1; --i) hundred.push_back(i);  // unsorted on purpose
  EXPECT_EQ(nearest_rank_quantile(hundred, 0.50), 50.0);
  EXPECT_EQ(nearest_rank_quantile(hundred, 0.99), 99.0);
  EXPECT_EQ(nearest_rank_quantile(hundred, 1.00), 100.0);
  EXPECT_EQ(nearest_rank_quantile({7.0}, 0.99), 7.0);
  EXPECT_EQ(nearest_rank_quantile({3.0, 1.0}, 0.50), 1.0);
  EXPECT_FALSE(nearest_rank_quantile({}, 0.5).has_value());
}

TEST(LatencySummary, QuantilesFollowTheWindowWhileCountAndSumCoverEverySample) {
  LatencySummary summary(4);
  for (int i = 0; i < 4; ++i) summary.record(100.0);
  for (double v : {4.0, 1.0, 3.0, 2.0}) summary.record(v);
  const LatencySummary::Snapshot s = summary.snapshot();
  EXPECT_EQ(s.count, 8);
  EXPECT_DOUBLE_EQ(s.sum_s, 410.0);
  EXPECT_EQ(s.window_count, 4u);
  EXPECT_EQ(s.p50_s, 2.0);
  EXPECT_EQ(s.p99_s, 4.0);
}

TEST(LatencySummary, IgnoresValuesThatAreNotDurations) {
  LatencySummary summary;
  summary.record(-1.0);
  summary.record(std::numeric_limits<double>::quiet_NaN());
  summary.record(std::numeric_limits<double>::infinity());
  summary.record(0.25);
  const LatencySummary::Snapshot s = summary.snapshot();
  EXPECT_EQ(s.count, 1);
  EXPECT_EQ(s.p99_s, 0.25);
}

TEST(LatencySummary, PrometheusTextBeforeAndAfterTheFirstSample) {
  LatencySummary summary;
  std::ostringstream empty;
  server::write_prometheus_summary(empty, "x_seconds", "Help.", summary.snapshot());
  EXPECT_EQ(empty.str(),
            "# HELP x_seconds Help.\n# TYPE x_seconds summary\nx_seconds{quantile=\"0.5\"} NaN\n"
            "x_seconds{quantile=\"0.99\"} NaN\nx_seconds_sum 0\nx_seconds_count 0\n");
  summary.record(0.004);
  summary.record(0.002);
  std::ostringstream two;
  server::write_prometheus_summary(two, "x_seconds", "Help.", summary.snapshot());
  EXPECT_THAT(two.str(), HasSubstr("x_seconds{quantile=\"0.5\"} 0.002\n"));
  EXPECT_THAT(two.str(), HasSubstr("x_seconds{quantile=\"0.99\"} 0.004\n"));
  EXPECT_THAT(two.str(), HasSubstr("x_seconds_sum 0.006\nx_seconds_count 2\n"));
}

/// The value on the line that starts with `prefix`, or -1 when there is none.
double metric(const std::string& text, const std::string& prefix) {
  std::istringstream lines(text);
  for (std::string line; std::getline(lines, line);) {
    if (line.rfind(prefix + " ", 0) == 0) return std::stod(line.substr(prefix.size() + 1));
  }
  return -1.0;
}

class PlanLatencyMetrics : public test::ServerTest {};

TEST_F(PlanLatencyMetrics, ALiveCellReportsOnePlanTimePerTrial) {
  const std::string before = as_admin(verb::get, "/api/v1/metrics").body();
  EXPECT_EQ(metric(before, "pickcell_plan_seconds_count"), 0.0);
  EXPECT_THAT(before, HasSubstr("pickcell_plan_seconds{quantile=\"0.99\"} NaN\n"));

  ASSERT_EQ(as_admin(verb::post, "/api/v1/cycles", R"({"recipe": "belly-rolling", "trials": 3})")
                .result_int(),
            202);
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(30);
  while (json_of(as_admin(verb::get, "/api/v1/cell"))["state"] != "Complete") {
    ASSERT_LT(std::chrono::steady_clock::now(), deadline) << "the cycle did not complete";
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  const std::string text = as_admin(verb::get, "/api/v1/metrics").body();
  EXPECT_THAT(text, HasSubstr("# TYPE pickcell_plan_seconds summary\n"));
  EXPECT_EQ(metric(text, "pickcell_plan_seconds_count"), 3.0);
  const double p50 = metric(text, "pickcell_plan_seconds{quantile=\"0.5\"}");
  const double p99 = metric(text, "pickcell_plan_seconds{quantile=\"0.99\"}");
  const double sum = metric(text, "pickcell_plan_seconds_sum");
  // Real plans take time, and a plan of a few thousand points well under a second.
  EXPECT_GT(p50, 0.0);
  EXPECT_LE(p50, p99);
  EXPECT_LT(p99, 1.0);
  // Three samples: the median is one of them and the 99th percentile the largest.
  EXPECT_GE(sum, p50 + p99);
  EXPECT_LE(sum, 3 * p99 + 1e-12);
}

}  // namespace
}  // namespace pickcell

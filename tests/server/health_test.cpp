// GET /health: ok, degraded (200) or failing (503), with reasons a plant
// monitor can alert on, and never the database's own error text.

#include <SQLiteCpp/Database.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <chrono>
#include <functional>
#include <thread>

#include "pickcell/server/api/health_report.hpp"
#include "server_fixture.hpp"

namespace pickcell {
namespace {

using json = nlohmann::json;
using test::http::verb;
using ::testing::HasSubstr;
using ::testing::Not;

std::vector<std::string> codes(const json& health) {
  std::vector<std::string> out;
  for (const json& r : health["reasons"]) out.push_back(r["code"]);
  return out;
}

TEST(HealthReport, SaysWhatIsWrongAndHowBad) {
  server::CellHealth h;
  h.state = PackmlState::kExecute;
  h.since_poll_s = 0.02;
  server::HealthReport report = server::health_report(h);
  EXPECT_EQ(report.status, test::http::status::ok);
  EXPECT_EQ(report.body["status"], "ok");
  EXPECT_EQ(report.body["cell"], "Execute");
  EXPECT_TRUE(report.body["reasons"].empty());

  h.devices_in_error = {"vacuum"};
  h.alarms.push_back({3, "error", "db_write", "the trial database could not be written: disk I/O",
                      "2026-12-16T09:00:00.000Z"});
  h.alarms.push_back({4, "warning", "no_piece", "the camera finds no piece", "now"});
  h.alarms.push_back({5, "error", "db_write", "the trial database could not be written: disk I/O",
                      "2026-12-16T09:00:01.000Z"});
  report = server::health_report(h);
  EXPECT_EQ(report.status, test::http::status::ok);
  EXPECT_EQ(report.body["status"], "degraded");
  EXPECT_EQ(codes(report.body), (std::vector<std::string>{"db_write_alarm", "device_error"}));
  EXPECT_THAT(report.body.dump(), HasSubstr("the vacuum is in Error"));
  // Two alarms, one condition: one reason, from the first alarm.
  EXPECT_THAT(report.body.dump(), HasSubstr("failed at 2026-12-16T09:00:00.000Z (2 alarms"));
  EXPECT_THAT(report.body.dump(), Not(HasSubstr("disk I/O")));  // the alarm's own text stays out

  h.since_poll_s = server::kSupervisionStaleS + 1.0;
  report = server::health_report(h);
  EXPECT_EQ(report.status, test::http::status::service_unavailable);
  EXPECT_EQ(report.body["status"], "failing");
  EXPECT_EQ(codes(report.body).front(), "cell_unsupervised");

  h.since_poll_s.reset();  // before the first poll: nothing is stale yet
  h.trial_write_failed = true;
  report = server::health_report(h);
  EXPECT_EQ(report.body["status"], "failing");
  EXPECT_EQ(codes(report.body).front(), "db_write_failing");
}

class Health : public test::ServerTest {
 protected:
  json health(int expected_status) {
    const auto response = call(verb::get, "/api/v1/health");
    EXPECT_EQ(response.result_int(), expected_status) << response.body();
    return json_of(response);
  }
  /// Polls /health until `done` holds (the db alarm is raised by the stream
  /// pump's 20 ms timer, a moment after the write failed).
  json health_until(const std::function<bool(const json&)>& done) {
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(20);
    json body;
    while (std::chrono::steady_clock::now() < deadline) {
      body = json_of(call(verb::get, "/api/v1/health"));
      if (done(body)) return body;
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    ADD_FAILURE() << "health never got there; it is " << body.dump();
    return body;
  }
  void run_cycle(int trials) {
    const auto started = call(verb::post, "/api/v1/cycles",
                              json{{"recipe", "belly-flat"}, {"trials", trials}}.dump(),
                              test::bearer(token_for("operator")));
    ASSERT_EQ(started.result_int(), 202) << started.body();
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
    while (std::chrono::steady_clock::now() < deadline) {
      if (json_of(as_admin(verb::get, "/api/v1/cell"))["state"] == "Complete") return;
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    FAIL() << "the cycle did not complete";
  }
  void sql(const std::string& statement) {
    SQLite::Database raw(config_.db.string(), SQLite::OPEN_READWRITE);
    raw.setBusyTimeout(5000);
    raw.exec(statement);
  }
};

TEST_F(Health, OkOnAFreshServer) {
  const json body = health(200);
  EXPECT_EQ(body["status"], "ok");
  EXPECT_EQ(body["cell"], "Idle");
  EXPECT_TRUE(body["reasons"].empty());
}

TEST_F(Health, AFailedTrialWriteFailsUntilOneIsWrittenThenDegradesUntilReset) {
  // The database refuses to store finished trials (as a full or broken disk
  // would); a trigger does it without touching the server.
  sql("CREATE TRIGGER refuse_trials BEFORE UPDATE ON trials "
      "BEGIN SELECT RAISE(ABORT, 'refused by the health test'); END");
  ASSERT_NO_FATAL_FAILURE(run_cycle(2));
  json body = health_until([](const json& h) { return codes(h).size() == 2; });
  EXPECT_EQ(body["status"], "failing");
  EXPECT_EQ(codes(body), (std::vector<std::string>{"db_write_failing", "db_write_alarm"}));
  health(503);
  EXPECT_THAT(body.dump(), Not(HasSubstr("refused by the health test")));

  // Writes work again: trials are stored, but the alarm waits for a person.
  sql("DROP TRIGGER refuse_trials");
  ASSERT_NO_FATAL_FAILURE(run_cycle(1));
  body = health(200);
  EXPECT_EQ(body["status"], "degraded");
  EXPECT_EQ(codes(body), std::vector<std::string>{"db_write_alarm"});

  const auto reset =
      call(verb::post, "/api/v1/cell/reset", "", test::bearer(token_for("operator")));
  ASSERT_EQ(reset.result_int(), 200) << reset.body();
  body = health_until([](const json& h) { return h["status"] == "ok"; });
  EXPECT_TRUE(body["reasons"].empty());
  health(200);
}

}  // namespace
}  // namespace pickcell

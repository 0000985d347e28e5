// The server over real sockets on loopback: keep-alive, static files, limits,
// slow clients, the connection cap, and the WebSocket stream.

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/socket.h>

#include <thread>

#include "server_fixture.hpp"

namespace pickcell {
namespace {

using json = nlohmann::json;
using test::http::verb;
using ::testing::HasSubstr;

class Loopback : public test::ServerTest {
 protected:
  void adjust(server::ServerConfig& config) const override {
    config.limits.read_timeout_s = 0.5;
    config.limits.max_connections = 8;
  }
};

TEST_F(Loopback, KeepAliveServesApiAndStaticFilesOnOneConnection) {
  test::HttpClient client(port());
  for (int i = 0; i < 3; ++i) {
    const auto health = client.send(verb::get, "/api/v1/health");
    ASSERT_EQ(health.result_int(), 200);
    EXPECT_TRUE(health.keep_alive());
  }
  const auto index = client.send(verb::get, "/");
  EXPECT_EQ(index.result_int(), 200);
  EXPECT_THAT(index.body(), HasSubstr("<title>pickcell</title>"));
  EXPECT_EQ(index[test::http::field::content_type], "text/html; charset=utf-8");
  const auto script = client.send(verb::get, "/js/main.js");
  EXPECT_EQ(script[test::http::field::content_type], "text/javascript; charset=utf-8");
  const auto cached =
      client.send(verb::get, "/js/main.js", "",
                  {{"If-None-Match", std::string(script[test::http::field::etag])}});
  EXPECT_EQ(cached.result_int(), 304);
  EXPECT_EQ(client.send(verb::post, "/index.html").result_int(), 405);
}

TEST_F(Loopback, PathTraversalFindsNothing) {
  for (const char* target : {"/../README.md", "/%2e%2e/README.md", "/%2E%2E%2FREADME.md",
                             "/..%2f..%2fetc%2fpasswd", "/web/../../README.md"}) {
    test::HttpClient client(port());
    const auto response = client.send(verb::get, target);
    EXPECT_EQ(response.result_int(), 404) << target;
    EXPECT_THAT(response.body(), ::testing::Not(HasSubstr("pickcell is")));
  }
}

TEST_F(Loopback, OversizedHeadersAndBodiesAreRefused) {
  {
    test::HttpClient client(port());
    const auto response =
        client.send(verb::get, "/api/v1/health", "", {{"X-Filler", std::string(9000, 'x')}});
    EXPECT_EQ(response.result_int(), 431);
  }
  {
    test::HttpClient client(port());
    const auto response =
        client.send(verb::post, "/api/v1/recipes", std::string(1024 * 1024 + 1, ' '),
                    test::bearer(admin_token_));
    EXPECT_EQ(response.result_int(), 413);
    EXPECT_EQ(response[test::http::field::content_type], "application/problem+json");
  }
  {  // exactly the limit is read, and judged by the handler (here: not JSON)
    test::HttpClient client(port());
    const auto response = client.send(verb::post, "/api/v1/recipes", std::string(1024 * 1024, ' '),
                                      test::bearer(admin_token_));
    EXPECT_EQ(response.result_int(), 400);
  }
}

TEST_F(Loopback, ASlowClientIsCutOffAfterTheReadTimeout) {
  test::HttpClient client(port());
  client.write_raw("GET /api/v1/health HTTP/1.1\r\nHost: 127.0.0.1\r\n");  // never finished
  const auto start = std::chrono::steady_clock::now();
  EXPECT_TRUE(client.closed_by_server());
  const double waited =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  EXPECT_GT(waited, 0.3);
  EXPECT_LT(waited, 5.0);
  // Others are served meanwhile and after.
  test::HttpClient other(port());
  EXPECT_EQ(other.send(verb::get, "/api/v1/health").result_int(), 200);
}

TEST_F(Loopback, ConnectionsPastTheCapGetServiceUnavailable) {
  std::vector<std::unique_ptr<test::HttpClient>> open;
  for (int i = 0; i < 8; ++i) {
    open.push_back(std::make_unique<test::HttpClient>(port()));
    ASSERT_EQ(open.back()->send(verb::get, "/api/v1/health").result_int(), 200);
  }
  test::HttpClient extra(port());
  EXPECT_EQ(extra.read().result_int(), 503);
  open.pop_back();
  // The slot comes back once the server notices the close.
  bool served = false;
  for (int attempt = 0; attempt < 200 && !served; ++attempt) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
    try {
      test::HttpClient again(port());
      served = again.send(verb::get, "/api/v1/health").result_int() == 200;
    } catch (const std::exception&) {
      // refused while the server had not yet seen the close
    }
  }
  EXPECT_TRUE(served);
}

TEST_F(Loopback, TheStreamRefusesForeignOriginsAndMissingCredentials) {
  EXPECT_THROW(test::StreamClient(port(), admin_token_, "http://evil.example"), std::exception);
  EXPECT_THROW(test::StreamClient(port(), "nope"), std::exception);
  EXPECT_NO_THROW(
      test::StreamClient(port(), admin_token_, "http://127.0.0.1:" + std::to_string(port())));
}

/// The stream's tests run the cell at 20 × real time: paced, so that the live
/// samples arrive at the rate a plant's would, only faster.
class Stream : public test::ServerTest {
 protected:
  double speed() const override { return 20.0; }
};

TEST_F(Stream, CarriesFullRateSamplesAndTrialResults) {
  test::StreamClient stream(port(), token_for("viewer"));
  EXPECT_EQ(stream.next()["topic"], "hello");
  stream.subscribe({"vacuum", "phase", "trial", "state"});
  EXPECT_EQ(stream.next()["topic"], "subscribed");
  ASSERT_EQ(as_admin(verb::post, "/api/v1/cycles", R"({"recipe": "belly-rolling", "trials": 2})")
                .result_int(),
            202);
  std::map<int, std::vector<double>> times_by_cup;
  struct Span {
    std::uint64_t trial;
    double first_s;
    double last_s;
  };
  std::vector<Span> frame_spans;
  std::map<std::uint64_t, double> trial_start_s;  // its first phase's start
  std::vector<json> trials;
  std::set<std::string> states;
  while (!states.count("Complete")) {
    const json frame = stream.next();
    if (frame["topic"] == "vacuum") {
      Span span{frame["trial"], 1e300, -1e300};
      for (const auto& cup : frame["cups"]) {
        auto& times = times_by_cup[cup["cup"]];
        for (std::size_t i = 0; i < cup["kpa"].size(); ++i) {
          times.push_back(cup["t0_s"].get<double>() + i * cup["dt_s"].get<double>());
          span.first_s = std::min(span.first_s, times.back());
          span.last_s = std::max(span.last_s, times.back());
        }
      }
      frame_spans.push_back(span);
    } else if (frame["topic"] == "phase") {
      auto [it, inserted] = trial_start_s.try_emplace(frame["trial"], frame["start_s"]);
      it->second = std::min(it->second, frame["start_s"].get<double>());
    } else if (frame["topic"] == "trial") {
      trials.push_back(frame);
    } else if (frame["topic"] == "state") {
      states.insert(frame["state"]);
    }
    ASSERT_NE(frame["topic"], "lost");
  }
  EXPECT_TRUE(states.count("Execute"));
  ASSERT_EQ(trials.size(), 2u);  // both stored before the cell said Complete
  EXPECT_TRUE(std::set<std::string>({"S", "FL", "FM", "FML"}).count(trials[0]["outcome"]));
  ASSERT_EQ(times_by_cup.size(), 3u);
  for (const auto& [cup, times] : times_by_cup) {
    ASSERT_GT(times.size(), 1000u) << cup;
    // Every sample at the sensor's 500 Hz, none missing between frames.
    const double span = times.back() - times.front();
    EXPECT_NEAR((times.size() - 1) / span, 500.0, 5.0) << cup;
  }
  // Each frame carries the samples of the trial it names, and only those.
  ASSERT_EQ(trial_start_s.size(), 2u);
  const auto second = std::next(trial_start_s.begin());
  for (const Span& span : frame_spans) {
    ASSERT_TRUE(trial_start_s.count(span.trial)) << span.trial;
    EXPECT_GE(span.first_s, trial_start_s[span.trial] - 1e-9) << "trial " << span.trial;
    if (span.trial == trial_start_s.begin()->first) {
      EXPECT_LT(span.last_s, second->second) << "a sample of the next trial";
    }
  }
}

}  // namespace
}  // namespace pickcell

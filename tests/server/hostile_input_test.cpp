// Hostile bytes over raw sockets against a live server: paths and queries that
// are not UTF-8, JSON nested 40 000 deep, broken chunked bodies, lying
// Content-Lengths and NUL bytes. Each gets a 4xx (or a clean close), and the
// server answers /health after each. Also: a handler that throws becomes a 500
// and nothing more, the stream's Origin check compares scheme, host and port,
// and 10 000 hostile requests leave the resident memory where it was.

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <fstream>
#include <new>

#include "pickcell/core/recipe_library.hpp"
#include "pickcell/db/access_store.hpp"
#include "pickcell/server/auth/authenticator.hpp"
#include "pickcell/server/http/io_pool.hpp"
#include "pickcell/server/http/listener.hpp"
#include "pickcell/server/http/problem.hpp"
#include "pickcell/server/http/request_dispatcher.hpp"
#include "pickcell/server/http/stream_hub.hpp"
#include "server_fixture.hpp"

namespace pickcell {
namespace {

using json = nlohmann::json;
using test::http::verb;
using ::testing::HasSubstr;
using ::testing::Not;

/// What the server did with raw bytes: its first answer's status (0 if it
/// closed without one) and body.
struct RawAnswer {
  int status = 0;
  std::string body;
  std::string content_type;
};

/// Sends raw bytes on a new connection and reads one answer. With
/// `half_close`, the client then stops sending, as one that lied about its
/// Content-Length and has nothing more would.
RawAnswer send_raw(unsigned short port, const std::string& bytes, bool half_close = false) {
  test::HttpClient client(port);
  client.stream().expires_after(std::chrono::seconds(20));
  RawAnswer answer;
  try {
    client.write_raw(bytes);
    if (half_close) client.stream().socket().shutdown(test::tcp::socket::shutdown_send);
    const auto response = client.read();
    answer.status = response.result_int();
    answer.body = response.body();
    answer.content_type = std::string(response[test::http::field::content_type]);
  } catch (const boost::system::system_error&) {
    // Closed without an answer (EOF or reset).
  }
  return answer;
}

std::string deep_json(int levels) { return std::string(levels, '[') + std::string(levels, ']'); }

std::string deep_recipe(int levels) {
  // A recipe object whose one member is nested `levels` deep.
  return R"({"name":"deep","gripper":)" + deep_json(levels) + "}";
}

std::string raw_post(const std::string& target, const std::string& body,
                     const std::string& auth = "") {
  std::string request = "POST " + target + " HTTP/1.1\r\nHost: 127.0.0.1\r\n";
  if (!auth.empty()) request += "Authorization: Bearer " + auth + "\r\n";
  request += "Content-Type: application/json\r\nContent-Length: " + std::to_string(body.size()) +
             "\r\n\r\n" + body;
  return request;
}

std::string raw_get(const std::string& target) {
  return "GET " + target + " HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n";
}

/// Resident memory of this process (the server runs in it), in bytes.
double resident_bytes() {
  std::ifstream statm("/proc/self/statm");
  long long size = 0;
  long long resident = 0;
  statm >> size >> resident;
  return static_cast<double>(resident) * static_cast<double>(sysconf(_SC_PAGESIZE));
}

class HostileInput : public test::ServerTest {
 protected:
  void adjust(server::ServerConfig& config) const override { config.limits.read_timeout_s = 2.0; }

  void expect_alive(const std::string& after) {
    test::HttpClient client(port());
    EXPECT_EQ(client.send(verb::get, "/api/v1/health").result_int(), 200) << "after " << after;
  }
  /// A 4xx problem document in our words, then /health answers.
  void expect_refused(const std::string& name, const RawAnswer& answer, int status) {
    EXPECT_EQ(answer.status, status) << name << ": " << answer.body;
    EXPECT_EQ(answer.content_type, "application/problem+json") << name;
    EXPECT_THAT(answer.body, Not(HasSubstr("json.exception"))) << name;
    EXPECT_TRUE(json::accept(answer.body)) << name;
    expect_alive(name);
  }
};

TEST_F(HostileInput, PathsAndQueriesThatAreNotUtf8GetA400) {
  const std::vector<std::string> targets = {"/%ff",
                                            "/%c0%af",
                                            "/%ed%a0%80",
                                            "/vendor/%ff",
                                            "/api/v1/%ff",
                                            "/api/v1/trials?outcome=%ff",
                                            "/api/v1/trials?%fe=1",
                                            "/\xff\xfe",
                                            "/api/v1/stream?token=%ff",
                                            "/%f4%90%80%80"};
  for (const std::string& target : targets) {
    const RawAnswer answer = send_raw(port(), raw_get(target));
    expect_refused(target, answer, 400);
    EXPECT_THAT(answer.body, HasSubstr("not valid UTF-8")) << target;
  }
  // Valid UTF-8 that only names nothing is still a plain 404.
  EXPECT_EQ(send_raw(port(), raw_get("/%c3%a9t%c3%a9")).status, 404);
}

TEST_F(HostileInput, TheQueryIsCheckedWhenAuthenticatedToo) {
  test::HttpClient client(port());
  const auto response =
      client.send(verb::get, "/api/v1/trials?outcome=%ff", "", test::bearer(admin_token_));
  EXPECT_EQ(response.result_int(), 400);
  EXPECT_THAT(response.body(), HasSubstr("not valid UTF-8"));
  EXPECT_THAT(response.body(), Not(HasSubstr("json.exception")));
}

TEST_F(HostileInput, DeepJsonIsRefusedWhileParsing) {
  const std::string deep = deep_recipe(40000);
  {
    const RawAnswer answer = send_raw(port(), raw_post("/api/v1/recipes", deep, admin_token_));
    expect_refused("POST /recipes 40000 deep", answer, 400);
    EXPECT_THAT(answer.body, HasSubstr("deeper than 64"));
  }
  {
    std::string put = raw_post("/api/v1/recipes/1", deep, admin_token_);
    put.replace(0, 4, "PUT");
    const RawAnswer answer = send_raw(port(), put);
    expect_refused("PUT /recipes/1 40000 deep", answer, 400);
    EXPECT_THAT(answer.body, HasSubstr("deeper than 64"));
  }
  {  // unauthenticated, to the login
    const RawAnswer answer = send_raw(port(), raw_post("/api/v1/login", deep_json(40000)));
    expect_refused("POST /login 40000 deep", answer, 400);
  }
  {  // as deep as allowed: judged as a recipe, with a capped pointer
    const std::string key(2000, 'k');
    std::string body = R"({"name":"wide","gripper":)";
    for (int i = 0; i < 60; ++i) body += "{\"" + key + "\":";
    body += "1" + std::string(60, '}') + "}";
    const RawAnswer answer = send_raw(port(), raw_post("/api/v1/recipes", body, admin_token_));
    expect_refused("60 levels of long keys", answer, 400);
    const json problem = json::parse(answer.body);
    EXPECT_THAT(problem["detail"].get<std::string>(), HasSubstr("unknown recipe field"));
    EXPECT_LE(problem["pointer"].get<std::string>().size(), 260u);
    EXPECT_LE(answer.body.size(), 2000u);
  }
}

TEST_F(HostileInput, BrokenFramingGetsA400OrAClose) {
  const std::string head =
      "POST /api/v1/login HTTP/1.1\r\nHost: 127.0.0.1\r\nContent-Type: application/json\r\n";
  // A chunk size that is not hex, and a chunk longer than its size.
  expect_refused("bad chunk size",
                 send_raw(port(), head + "Transfer-Encoding: chunked\r\n\r\nzz\r\n{}\r\n0\r\n\r\n"),
                 400);
  expect_refused(
      "chunk overrun",
      send_raw(port(), head + "Transfer-Encoding: chunked\r\n\r\n2\r\n{}xyz\r\n0\r\n\r\n"), 400);
  expect_refused("Content-Length not a number",
                 send_raw(port(), head + "Content-Length: 1x\r\n\r\n{}"), 400);
  expect_refused("two Content-Lengths",
                 send_raw(port(), head + "Content-Length: 2\r\nContent-Length: 3\r\n\r\n{}"), 400);
  // Longer than the body: the client stops sending, the message is incomplete.
  expect_refused("Content-Length longer than the body",
                 send_raw(port(), head + "Content-Length: 100\r\n\r\n{\"username\":\"a\"}", true),
                 400);
  // Shorter than the body: the first 5 bytes are the body (not JSON), the
  // rest is a request of its own (not HTTP).
  expect_refused("Content-Length shorter than the body",
                 send_raw(port(), head + "Content-Length: 5\r\n\r\n{\"username\":\"a\"}"), 400);
  // Longer, and the client waits: the read timeout closes the connection.
  const RawAnswer waiting = send_raw(port(), head + "Content-Length: 100\r\n\r\n{}");
  EXPECT_EQ(waiting.status, 0) << waiting.body;
  expect_alive("a Content-Length the client never fills");
}

TEST_F(HostileInput, NulBytesGetA400) {
  using namespace std::string_literals;
  expect_refused("NUL in the path", send_raw(port(), "GET /api/v1/he\0alth HTTP/1.1\r\n\r\n"s),
                 400);
  expect_refused("encoded NUL in the path", send_raw(port(), raw_get("/api/v1/health%00")), 400);
  expect_refused("NUL in a header",
                 send_raw(port(),
                          "GET /api/v1/health HTTP/1.1\r\nHost: 127.0.0.1\r\n"
                          "X-Note: a\0b\r\n\r\n"s),
                 400);
  expect_refused(
      "NUL in the body",
      send_raw(port(), raw_post("/api/v1/login", "{\"username\":\"a\0\",\"password\":\"b\"}"s)),
      400);
  expect_refused("NUL in a recipe",
                 send_raw(port(), raw_post("/api/v1/recipes", "{\"name\":\"x\"}\0"s, admin_token_)),
                 400);
}

TEST_F(HostileInput, TheStreamComparesTheOriginsSchemeHostAndPort) {
  const std::string own = "127.0.0.1:" + std::to_string(port());
  EXPECT_NO_THROW(test::StreamClient(port(), admin_token_, "http://" + own));
  EXPECT_NO_THROW(test::StreamClient(port(), admin_token_, "HTTP://" + own));
  for (const std::string& origin :
       std::vector<std::string>{"https://" + own, "ws://" + own, "http://127.0.0.1:1",
                                "http://127.0.0.1", "http://localhost:" + std::to_string(port()),
                                "null", "http://" + own + "/path", "http://" + own + ".evil"}) {
    EXPECT_THROW(test::StreamClient(port(), admin_token_, origin), boost::system::system_error)
        << origin;
  }
}

TEST_F(HostileInput, TenThousandHostileRequestsLeaveTheMemoryBounded) {
  const std::string deep = deep_recipe(40000);
  const std::vector<std::string> keep_alive_cases = {
      raw_get("/%ff"),
      raw_get("/%c0%af"),
      raw_get("/api/v1/%ed%a0%80"),
      raw_get("/api/v1/trials?outcome=%ff"),
      raw_get("/vendor/%ff"),
      raw_get("/api/v1/health%00"),
      raw_get("/api/v1/" + std::string(2000, 'x')),
  };
  const std::vector<std::string> closing_cases = {
      "GET /a\xff\x01 HTTP/1.1\r\n\r\n",
      "POST /api/v1/login HTTP/1.1\r\nTransfer-Encoding: chunked\r\n\r\nzz\r\n",
      "GET /api/v1/health HTTP/1.1\r\nX: a\x01\r\n\r\n",
  };
  const auto run = [&](int requests) {
    int refused = 0;
    test::HttpClient client(port());
    for (int i = 0; i < requests; ++i) {
      RawAnswer answer;
      if (i % 100 == 0) {  // deep bodies, authenticated (each one is audited)
        answer = send_raw(port(), raw_post("/api/v1/recipes", deep, admin_token_));
      } else if (i % 10 == 0) {
        answer = send_raw(port(), closing_cases[(i / 10) % closing_cases.size()]);
      } else {
        client.write_raw(keep_alive_cases[i % keep_alive_cases.size()]);
        answer.status = client.read().result_int();
      }
      if (answer.status >= 400 && answer.status < 500) ++refused;
    }
    return refused;
  };
  run(1000);  // warm up: caches, the log's buffers, the allocator's arenas
  const double before = resident_bytes();
  const int refused = run(10000);
  const double after = resident_bytes();
  std::printf(
      "hostile mix: 10000 requests, %d refused with 4xx; RSS %.1f MB before, %.1f MB "
      "after, growth %.2f MB\n",
      refused, before / 1e6, after / 1e6, (after - before) / 1e6);
  EXPECT_EQ(refused, 10000);
#if defined(__SANITIZE_ADDRESS__)
  // ASan holds freed blocks in its quarantine (256 MB) and adds shadow pages:
  // the RSS bound is checked in the release build, not here.
  std::printf("RSS bound not checked under AddressSanitizer\n");
#else
  EXPECT_LT(after - before, 20e6);
#endif
  expect_alive("the hostile mix");
}

/// A server of our own router, to make handlers throw.
class ThrowingHandlers : public test::TempDirTest {
 protected:
  void SetUp() override {
    TempDirTest::SetUp();
    access_ = std::make_unique<db::AccessStore>(file("access.db"), db::PasswordCost::minimum());
    auth_ = std::make_unique<server::Authenticator>(*access_, 3600.0, 5);
    server::Router router;
    const auto add = [&](const std::string& name, bool slow, server::Handler handler) {
      router.add({verb::get, "/api/v1/" + name, server::Right::kPublic, std::move(handler), slow});
    };
    add("int", false, [](server::RequestContext&) -> server::Response { throw 42; });
    add("bad-alloc", true,
        [](server::RequestContext&) -> server::Response { throw std::bad_alloc(); });
    add("ok", false, [](server::RequestContext& c) {
      return server::text_response(c.request, "ok", "text/plain");
    });
    dispatcher_ = std::make_unique<server::RequestDispatcher>(
        std::move(router), *auth_, *access_, nullptr, metrics_, std::vector<std::string>{}, "http",
        1);
    listener_ = std::make_shared<server::Listener>(
        pool_, test::tcp::endpoint(test::net::ip::make_address("127.0.0.1"), 0), *dispatcher_, hub_,
        limits_);
    listener_->run();
    pool_.start();
  }
  void TearDown() override {
    listener_->stop();
    pool_.stop();
    dispatcher_.reset();
    TempDirTest::TearDown();
  }

  server::ServerLimits limits_;
  server::IoPool pool_{1};
  server::RequestMetrics metrics_;
  server::StreamHub hub_;
  std::unique_ptr<db::AccessStore> access_;
  std::unique_ptr<server::Authenticator> auth_;
  std::unique_ptr<server::RequestDispatcher> dispatcher_;
  std::shared_ptr<server::Listener> listener_;
};

TEST_F(ThrowingHandlers, AnExceptionIsA500ForThatRequestOnly) {
  test::HttpClient client(listener_->port());
  for (const char* target : {"/api/v1/int", "/api/v1/bad-alloc"}) {
    const auto response = client.send(verb::get, target);
    EXPECT_EQ(response.result_int(), 500) << target;
    EXPECT_EQ(json::parse(response.body())["detail"], "internal error") << target;
    // The same connection and a new one are both still served.
    EXPECT_EQ(client.send(verb::get, "/api/v1/ok").body(), "ok") << target;
    test::HttpClient other(listener_->port());
    EXPECT_EQ(other.send(verb::get, "/api/v1/ok").result_int(), 200) << target;
  }
}

TEST_F(ThrowingHandlers, AHandlerThatThrowsOnTheIoThreadDoesNotEndIt) {
  // Straight onto the I/O context, past every handler's own catch.
  boost::asio::post(pool_.main(), [] { throw std::runtime_error("escaped"); });
  boost::asio::post(pool_.main(), [] { throw 7; });
  test::HttpClient client(listener_->port());
  EXPECT_EQ(client.send(verb::get, "/api/v1/ok").result_int(), 200);
}

}  // namespace
}  // namespace pickcell

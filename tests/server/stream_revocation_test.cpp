// Issue 9: an open stream is checked again, not only at its handshake. When
// its credential stops holding (user locked, removed or given a new password,
// token revoked, session logged out or expired) the server closes it within a
// second with a policy-violation close frame (1008) that says why; streams on
// other credentials go on.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdio>

#include "cli_run.hpp"
#include "server_fixture.hpp"

namespace pickcell {
namespace {

using json = nlohmann::json;
using test::http::verb;
using ::testing::HasSubstr;
namespace websocket = boost::beast::websocket;

struct Closed {
  websocket::close_reason reason;
  double after_s;  ///< from just before the change to the close frame
};

class StreamRevocation : public test::ServerTest {
 protected:
  /// Runs `change`, then reads `stream` until the server closes it.
  template <typename Change>
  Closed close_after(test::StreamClient& stream, Change&& change) {
    EXPECT_EQ(stream.next()["topic"], "hello");  // the stream is open
    const auto start = std::chrono::steady_clock::now();
    change();
    Closed closed{stream.read_until_closed(), 0.0};
    closed.after_s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return closed;
  }
  void add_operator() {
    ASSERT_EQ(as_admin(verb::post, "/api/v1/users",
                       R"({"username": "olga", "password": "operator-pw", "role": "operator"})")
                  .result_int(),
              201);
  }
  test::StreamClient stream_of(const test::BrowserSession& session) {
    return test::StreamClient(port(), "", "", 0, {{"Cookie", session.cookie}});
  }
  /// A stream on another credential is still served.
  static void still_served(test::StreamClient& stream) {
    EXPECT_EQ(stream.next()["topic"], "hello");
    stream.subscribe({"state"});
    EXPECT_EQ(stream.next_of("subscribed", 10)["topic"], "subscribed");
  }
};

void expect_policy_close(const Closed& closed, const std::string& why) {
  std::printf("stream closed %.0f ms after the change: %u \"%s\"\n", closed.after_s * 1e3,
              static_cast<unsigned>(closed.reason.code), closed.reason.reason.c_str());
  EXPECT_EQ(closed.reason.code, websocket::close_code::policy_error);
  EXPECT_THAT(std::string(closed.reason.reason.c_str()), HasSubstr(why));
  EXPECT_LT(closed.after_s, 1.0);
}

TEST_F(StreamRevocation, ARevokedTokensStreamCloses) {
  const std::string mes = token_for("mes");
  test::StreamClient revoked(port(), mes);
  test::StreamClient other(port(), token_for("viewer"));
  const Closed closed = close_after(revoked, [&] {
    ASSERT_EQ(as_admin(verb::delete_, "/api/v1/tokens/t-mes").result_int(), 204);
  });
  expect_policy_close(closed, "revoked");
  still_served(other);
  EXPECT_THROW(test::StreamClient(port(), mes), std::exception);  // and cannot come back
}

TEST_F(StreamRevocation, ALockedUsersStreamsClose) {
  add_operator();
  const auto olga = log_in("olga", "operator-pw");
  test::StreamClient first = stream_of(olga);
  test::StreamClient second = stream_of(olga);  // another tab, the same session
  test::StreamClient admins = stream_of(admin_session_);
  const Closed closed = close_after(first, [&] {
    ASSERT_EQ(as_admin(verb::put, "/api/v1/users/olga", R"({"locked": true})").result_int(), 200);
  });
  expect_policy_close(closed, "locked");
  EXPECT_EQ(second.next()["topic"], "hello");
  EXPECT_EQ(second.read_until_closed().code, websocket::close_code::policy_error);
  still_served(admins);
}

TEST_F(StreamRevocation, ARemovedUsersStreamCloses) {
  add_operator();
  test::StreamClient stream = stream_of(log_in("olga", "operator-pw"));
  const Closed closed = close_after(
      stream, [&] { ASSERT_EQ(as_admin(verb::delete_, "/api/v1/users/olga").result_int(), 204); });
  // The user's sessions go with the user.
  expect_policy_close(closed, "session");
}

TEST_F(StreamRevocation, ANewPasswordClosesTheStreamsOfTheOldSessions) {
  add_operator();
  test::StreamClient stream = stream_of(log_in("olga", "operator-pw"));
  const Closed closed = close_after(stream, [&] {
    ASSERT_EQ(
        as_admin(verb::put, "/api/v1/users/olga", R"({"password": "a-new-password"})").result_int(),
        200);
  });
  expect_policy_close(closed, "session has ended");
  // The new password opens a new stream.
  test::StreamClient again = stream_of(log_in("olga", "a-new-password"));
  EXPECT_EQ(again.next()["user"], "olga");
}

TEST_F(StreamRevocation, LoggingOutClosesTheSessionsStream) {
  add_operator();
  const auto olga = log_in("olga", "operator-pw");
  test::StreamClient stream = stream_of(olga);
  const Closed closed = close_after(stream, [&] {
    ASSERT_EQ(call(verb::post, "/api/v1/logout", "", olga.headers()).result_int(), 204);
  });
  expect_policy_close(closed, "session has ended");
}

TEST_F(StreamRevocation, AChangeMadeByTheCliInAnotherProcessIsSeenToo) {
  add_operator();
  test::StreamClient stream = stream_of(log_in("olga", "operator-pw"));
  const Closed closed = close_after(stream, [&] {
    const auto run = test::run_cli("user set olga --lock --db " + config_.db.string());
    ASSERT_EQ(run.exit_code, 0) << run.output;
  });
  EXPECT_EQ(closed.reason.code, websocket::close_code::policy_error);
  EXPECT_THAT(std::string(closed.reason.reason.c_str()), HasSubstr("locked"));
  // The CLI's own start-up is in the time; the re-check adds at most a round.
  EXPECT_LT(closed.after_s, 3.0);
}

/// Sessions that live 1.5 s.
class ShortSessions : public StreamRevocation {
 protected:
  void adjust(server::ServerConfig& config) const override { config.limits.session_ttl_s = 1.5; }
};

TEST_F(ShortSessions, AnExpiredSessionsStreamCloses) {
  add_operator();
  const auto start = std::chrono::steady_clock::now();
  test::StreamClient stream = stream_of(log_in("olga", "operator-pw"));
  test::StreamClient by_token(port(), admin_token_);  // tokens do not expire
  EXPECT_EQ(stream.next()["topic"], "hello");
  const auto reason = stream.read_until_closed();
  const double lived_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  EXPECT_EQ(reason.code, websocket::close_code::policy_error);
  EXPECT_THAT(std::string(reason.reason.c_str()), HasSubstr("expired"));
  EXPECT_GT(lived_s, 1.4);
  EXPECT_LT(lived_s, 1.5 + 1.0);
  still_served(by_token);
}

}  // namespace
}  // namespace pickcell

// Issue 9, auth: the login answer holds no secret and a session's secret works
// only as its cookie; login limiting per (name, address) with a doubling
// lockout and per address over all names, every failure audited; user updates
// in one transaction, and the last active admin kept.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "pickcell/server/auth/login_limiter.hpp"
#include "server_fixture.hpp"

namespace pickcell {
namespace {

using json = nlohmann::json;
using server::LoginLimiter;
using server::LoginLimits;
using std::chrono::seconds;
using test::bearer;
using test::http::verb;
using ::testing::HasSubstr;

// --- the limiter alone, on a clock of our own ---

LoginLimits small_limits() {
  LoginLimits limits;
  limits.failures_per_name = 3;
  limits.failures_per_address = 10;
  limits.first_lockout = seconds(30);
  limits.longest_lockout = seconds(300);
  return limits;
}

TEST(LoginLimiter, APairIsLockedOutPastTheLimitAndEachFurtherFailureDoublesIt) {
  LoginLimiter limiter(small_limits());
  auto t = LoginLimiter::Clock::now();
  for (int i = 0; i < 3; ++i) {
    EXPECT_FALSE(limiter.retry_after_s("admin", "10.0.0.66", t));
    limiter.record_failure("admin", "10.0.0.66", t);
  }
  EXPECT_EQ(limiter.retry_after_s("admin", "10.0.0.66", t), 30);
  EXPECT_EQ(limiter.retry_after_s("admin", "10.0.0.66", t + seconds(10)), 20);
  // Each failure after a lockout ends doubles the next: 60, 120, 240, then the cap.
  int lockout = 30;
  for (const int expected : {60, 120, 240, 300, 300}) {
    t += seconds(lockout + 1);
    lockout = expected;
    EXPECT_FALSE(limiter.retry_after_s("admin", "10.0.0.66", t));
    limiter.record_failure("admin", "10.0.0.66", t);
    EXPECT_EQ(limiter.retry_after_s("admin", "10.0.0.66", t), expected);
  }
}

TEST(LoginLimiter, AStrangerElsewhereDoesNotLockTheNameOut) {
  LoginLimiter limiter(small_limits());
  const auto t = LoginLimiter::Clock::now();
  for (int i = 0; i < 3; ++i) limiter.record_failure("admin", "10.0.0.66", t);
  EXPECT_TRUE(limiter.retry_after_s("admin", "10.0.0.66", t));
  EXPECT_FALSE(limiter.retry_after_s("admin", "10.0.0.7", t));  // the admin's own desk
  EXPECT_FALSE(limiter.retry_after_s("olga", "10.0.0.66", t));  // the address, for now
}

TEST(LoginLimiter, AnAddressIsRefusedPastItsLimitOverAllNames) {
  LoginLimiter limiter(small_limits());
  const auto t = LoginLimiter::Clock::now();
  // Ten names, one failure each: no pair is near its limit.
  for (int i = 0; i < 10; ++i) {
    EXPECT_FALSE(limiter.retry_after_s("user" + std::to_string(i), "10.0.0.66", t + seconds(i)));
    limiter.record_failure("user" + std::to_string(i), "10.0.0.66", t + seconds(i));
  }
  EXPECT_EQ(limiter.retry_after_s("someone-else", "10.0.0.66", t + seconds(10)), 50);
  EXPECT_FALSE(limiter.retry_after_s("someone-else", "10.0.0.7", t + seconds(10)));
  // The window slides: the first failure ages out after a minute.
  EXPECT_FALSE(limiter.retry_after_s("someone-else", "10.0.0.66", t + seconds(60)));
}

TEST(LoginLimiter, ASuccessClearsItsPairButNotItsAddress) {
  LoginLimits limits = small_limits();
  limits.failures_per_address = 5;
  LoginLimiter limiter(limits);
  const auto t = LoginLimiter::Clock::now();
  limiter.record_failure("olga", "10.0.0.66", t);
  limiter.record_failure("olga", "10.0.0.66", t);
  limiter.record_success("olga", "10.0.0.66");
  limiter.record_failure("olga", "10.0.0.66", t);
  limiter.record_failure("olga", "10.0.0.66", t);
  EXPECT_FALSE(limiter.retry_after_s("olga", "10.0.0.66", t));  // two in a row, not four
  limiter.record_success("olga", "10.0.0.66");
  EXPECT_FALSE(limiter.retry_after_s("admin", "10.0.0.66", t));
  limiter.record_failure("ivan", "10.0.0.66", t);
  // The success forgave nothing of the address: five failures from it.
  EXPECT_TRUE(limiter.retry_after_s("admin", "10.0.0.66", t));
  EXPECT_FALSE(limiter.retry_after_s("admin", "10.0.0.7", t));
}

TEST(LoginLimiter, ItsMemoryIsBounded) {
  LoginLimits limits = small_limits();
  limits.max_entries = 50;
  LoginLimiter limiter(limits);
  const auto t = LoginLimiter::Clock::now();
  for (int i = 0; i < 2000; ++i) {
    const std::string n = std::to_string(i);  // a new name from a new address each time
    limiter.record_failure(n, n + ".addr", t);
  }
  EXPECT_LE(limiter.entries(), 100u);
  // Quiet entries (no failure for the longest lockout) are forgotten.
  limiter.record_failure("last", "10.9.9.9", t + seconds(301));
  EXPECT_EQ(limiter.entries(), 2u);
}

// --- through the server's pipeline ---

class AuthHardening : public test::ServerTest {
 protected:
  test::HttpResponse login_from(const std::string& remote, const std::string& user,
                                const std::string& password) {
    return server_->dispatch(
        test::make_request(verb::post, "/api/v1/login",
                           json{{"username", user}, {"password", password}}.dump()),
        remote);
  }
  /// The audit entries of failed logins (newest first).
  std::vector<json> failed_logins() {
    std::vector<json> out;
    const json audit = json_of(as_admin(verb::get, "/api/v1/audit?limit=1000"));
    for (const auto& e : audit["entries"]) {
      if (e["action"] == "POST /api/v1/login" &&
          e["result"].get<std::string>().rfind("200", 0) != 0)
        out.push_back(e);
    }
    return out;
  }
  void add_user(const std::string& name, const std::string& role) {
    ASSERT_EQ(
        as_admin(verb::post, "/api/v1/users",
                 json{{"username", name}, {"password", name + "-password"}, {"role", role}}.dump())
            .result_int(),
        201);
  }
};

TEST_F(AuthHardening, TheLoginAnswerGivesTheCsrfTokenAndNeverTheCookiesSecret) {
  const auto login = login_from("127.0.0.1", "admin", test::kAdminPassword);
  ASSERT_EQ(login.result_int(), 200);
  const auto session = test::BrowserSession::from_login(login);
  ASSERT_FALSE(session.secret().empty());
  EXPECT_EQ(login.body().find(session.secret()), std::string::npos) << login.body();
  const json body = json_of(login);
  EXPECT_FALSE(body.contains("token"));
  EXPECT_EQ(body["csrf"], session.csrf);
  EXPECT_EQ(body["user"], "admin");
  // The cookie works (with CSRF on changes); the same secret as Bearer does not.
  EXPECT_EQ(call(verb::get, "/api/v1/users", "", {{"Cookie", session.cookie}}).result_int(), 200);
  EXPECT_EQ(call(verb::get, "/api/v1/users", "", bearer(session.secret())).result_int(), 401);
  EXPECT_EQ(call(verb::post, "/api/v1/cell/stop", "", bearer(session.secret())).result_int(), 401);
  EXPECT_EQ(call(verb::post, "/api/v1/cell/stop", "", {{"Cookie", session.cookie}}).result_int(),
            403);
  EXPECT_EQ(call(verb::post, "/api/v1/cell/stop", "", session.headers()).result_int(), 200);
  // GET /session gives a cookie session its CSRF token, never the secret.
  const auto who = call(verb::get, "/api/v1/session", "", {{"Cookie", session.cookie}});
  EXPECT_EQ(who.body().find(session.secret()), std::string::npos);
  EXPECT_EQ(json_of(who)["via"], "session");
  // An API token is a Bearer credential as before.
  EXPECT_EQ(json_of(call(verb::get, "/api/v1/session", "", bearer(admin_token_)))["via"], "token");
}

TEST_F(AuthHardening, ASessionSecretCannotOpenTheStreamAsTokenOrBearer) {
  const auto session = log_in("admin", test::kAdminPassword);
  EXPECT_THROW(test::StreamClient(port(), session.secret()), std::exception);
  EXPECT_THROW(test::StreamClient(port(), "", "", 0, bearer(session.secret())), std::exception);
  test::StreamClient by_cookie(port(), "", "", 0, {{"Cookie", session.cookie}});
  EXPECT_EQ(by_cookie.next()["user"], "admin");
  test::StreamClient by_token(port(), admin_token_);
  EXPECT_EQ(by_token.next()["user"], "t-admin");
}

TEST_F(AuthHardening, AStrangerCannotLockTheAdminOutFromAnotherAddress) {
  for (int i = 0; i < 5; ++i)
    EXPECT_EQ(login_from("10.0.0.66", "admin", "guess-" + std::to_string(i)).result_int(), 401);
  const auto refused = login_from("10.0.0.66", "admin", test::kAdminPassword);
  EXPECT_EQ(refused.result_int(), 429);
  EXPECT_EQ(refused[test::http::field::content_type], "application/problem+json");
  const int retry_after = std::stoi(std::string(refused[test::http::field::retry_after]));
  EXPECT_GE(retry_after, 29);
  EXPECT_LE(retry_after, 30);
  // The admin at their own desk logs in at once.
  EXPECT_EQ(login_from("10.0.0.7", "admin", test::kAdminPassword).result_int(), 200);
  // Every failure is audited, the refused one too, with the address.
  const auto failures = failed_logins();
  ASSERT_EQ(failures.size(), 6u);
  EXPECT_THAT(failures[0]["result"].get<std::string>(), HasSubstr("429"));
  for (std::size_t i = 1; i < failures.size(); ++i)
    EXPECT_THAT(failures[i]["result"].get<std::string>(), HasSubstr("401"));
  for (const auto& f : failures) {
    EXPECT_EQ(f["remote"], "10.0.0.66");
    EXPECT_EQ(f["actor"], "admin");
  }
}

TEST_F(AuthHardening, AnAddressGuessingAcrossNamesIsStopped) {
  // 20 failures a minute over all names (the default limit 5 × 4), each name
  // tried fewer than 5 times.
  for (int i = 0; i < 20; ++i) {
    EXPECT_EQ(login_from("10.0.0.66", "name" + std::to_string(i % 7), "guess").result_int(), 401)
        << i;
  }
  const auto refused = login_from("10.0.0.66", "admin", test::kAdminPassword);
  EXPECT_EQ(refused.result_int(), 429);
  EXPECT_FALSE(refused[test::http::field::retry_after].empty());
  EXPECT_EQ(login_from("10.0.0.7", "admin", test::kAdminPassword).result_int(), 200);
  EXPECT_EQ(failed_logins().size(), 21u);
}

TEST_F(AuthHardening, TheLastActiveAdminCannotBeLockedDemotedOrRemoved) {
  const auto locked = as_admin(verb::put, "/api/v1/users/admin", R"({"locked": true})");
  EXPECT_EQ(locked.result_int(), 409);
  EXPECT_EQ(locked[test::http::field::content_type], "application/problem+json");
  EXPECT_THAT(json_of(locked)["detail"].get<std::string>(), HasSubstr("last active admin"));
  EXPECT_EQ(as_admin(verb::put, "/api/v1/users/admin", R"({"role": "engineer"})").result_int(),
            409);
  // By token (a session may not remove its own user anyway).
  EXPECT_EQ(call(verb::delete_, "/api/v1/users/admin", "", bearer(admin_token_)).result_int(), 409);
  const json admin = json_of(as_admin(verb::get, "/api/v1/users"))["users"][0];
  EXPECT_EQ(admin["username"], "admin");
  EXPECT_EQ(admin["role"], "admin");
  EXPECT_EQ(admin["locked"], false);
  // With a second admin, the first may go.
  add_user("ivan", "admin");
  EXPECT_EQ(call(verb::put, "/api/v1/users/admin", R"({"role": "engineer"})", bearer(admin_token_))
                .result_int(),
            200);
  EXPECT_EQ(call(verb::put, "/api/v1/users/ivan", R"({"locked": true})", bearer(admin_token_))
                .result_int(),
            409);
}

TEST_F(AuthHardening, AUserUpdateWritesAllItsFieldsOrNone) {
  add_user("olga", "operator");
  const auto olga = log_in("olga", "olga-password");
  // A bad password after a good role and lock: nothing changes.
  const auto bad = as_admin(verb::put, "/api/v1/users/olga",
                            R"({"role": "engineer", "locked": true, "password": "short"})");
  EXPECT_EQ(bad.result_int(), 400);
  EXPECT_EQ(json_of(bad)["pointer"], "/password");
  const auto bad_role =
      as_admin(verb::put, "/api/v1/users/olga", R"({"locked": true, "role": "root"})");
  EXPECT_EQ(bad_role.result_int(), 400);
  json user;
  const json users = json_of(as_admin(verb::get, "/api/v1/users"));
  for (const auto& u : users["users"])
    if (u["username"] == "olga") user = u;
  EXPECT_EQ(user["role"], "operator");
  EXPECT_EQ(user["locked"], false);
  EXPECT_EQ(call(verb::get, "/api/v1/cell", "", {{"Cookie", olga.cookie}}).result_int(), 200);
  // All three at once.
  const auto good = as_admin(verb::put, "/api/v1/users/olga",
                             R"({"role": "engineer", "locked": true, "password": "long-enough"})");
  ASSERT_EQ(good.result_int(), 200) << good.body();
  EXPECT_EQ(json_of(good)["role"], "engineer");
  EXPECT_EQ(json_of(good)["locked"], true);
  EXPECT_EQ(call(verb::get, "/api/v1/cell", "", {{"Cookie", olga.cookie}}).result_int(), 401);
  EXPECT_EQ(as_admin(verb::put, "/api/v1/users/nobody", R"({"locked": true})").result_int(), 404);
}

}  // namespace
}  // namespace pickcell

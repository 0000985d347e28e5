// The route table, URL decoding and the login limiter, without a server.

#include "pickcell/server/http/router.hpp"

#include <gtest/gtest.h>

#include "pickcell/server/auth/login_limiter.hpp"
#include "pickcell/server/http/problem.hpp"

namespace pickcell::server {
namespace {

Router table() {
  Router router;
  auto ok = [](RequestContext&) { return Response{}; };
  router.add({http::verb::get, "/api/v1/recipes", Right::kRead, ok});
  router.add({http::verb::get, "/api/v1/recipes/{id}", Right::kRead, ok});
  router.add({http::verb::put, "/api/v1/recipes/{id}", Right::kEditRecipes, ok});
  router.add({http::verb::get, "/api/v1/recipes/{id}/versions", Right::kRead, ok});
  return router;
}

TEST(Router, MatchesPatternsAndCollectsParameters) {
  const Router router = table();
  const RouteMatch m = router.match(http::verb::put, "/api/v1/recipes/7");
  ASSERT_TRUE(m.route);
  EXPECT_EQ(m.route->pattern, "/api/v1/recipes/{id}");
  EXPECT_EQ(m.params.at("id"), "7");
  EXPECT_EQ(router.match(http::verb::get, "/api/v1/recipes/7/versions").params.at("id"), "7");
  EXPECT_TRUE(router.match(http::verb::get, "/api/v1/recipes/").allowed.empty());
  EXPECT_TRUE(router.match(http::verb::get, "/api/v1/recipes/7/x").allowed.empty());
}

TEST(Router, AKnownPathWithAnotherMethodListsTheAllowedOnes) {
  const RouteMatch m = table().match(http::verb::delete_, "/api/v1/recipes/7");
  EXPECT_FALSE(m.route);
  EXPECT_EQ(m.allowed, (std::vector<http::verb>{http::verb::get, http::verb::put}));
}

TEST(Router, TargetsAreDecodedAndBadEscapesRefused) {
  std::string path;
  std::map<std::string, std::string> query;
  split_target("/api/v1/recipes/belly%2Dflat?recipe=a+b&outcome=FL&x", path, query);
  EXPECT_EQ(path, "/api/v1/recipes/belly-flat");
  EXPECT_EQ(query.at("recipe"), "a b");
  EXPECT_EQ(query.at("outcome"), "FL");
  EXPECT_EQ(query.at("x"), "");
  EXPECT_EQ(url_decode("%2e%2E/"), "../");
  EXPECT_THROW(url_decode("%4"), ApiError);
  EXPECT_THROW(url_decode("%zz"), ApiError);
}

TEST(LoginLimiter, RefusesPastTheLimitUntilTheMinutePasses) {
  LoginLimiter limiter(3);
  const auto t0 = LoginLimiter::Clock::now();
  for (int i = 0; i < 3; ++i) {
    EXPECT_FALSE(limiter.retry_after_s("olga", "10.0.0.1", t0));
    limiter.record_failure("olga", "10.0.0.1", t0);
  }
  EXPECT_EQ(limiter.retry_after_s("olga", "10.0.0.9", t0), 60);  // by name
  EXPECT_TRUE(limiter.retry_after_s("ivan", "10.0.0.1", t0));    // by address
  EXPECT_FALSE(limiter.retry_after_s("ivan", "10.0.0.9", t0));
  EXPECT_FALSE(limiter.retry_after_s("olga", "10.0.0.9", t0 + std::chrono::seconds(61)));
}

}  // namespace
}  // namespace pickcell::server

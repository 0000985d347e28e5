// A server killed during a cycle: at its next start the cycle is ended, and
// GET /cycles/{id} says so, so that an MES waiting for the end sees it.

#include <gtest/gtest.h>

#include "pickcell/core/recipe_library.hpp"
#include "pickcell/db/trial_store.hpp"
#include "server_fixture.hpp"

namespace pickcell {
namespace {

using json = nlohmann::json;
using test::http::verb;

class CycleRecoveryApi : public test::ServerTest {};

TEST_F(CycleRecoveryApi, ACycleTheServerDiedInIsShownEndedAfterTheRestart) {
  server_.reset();
  std::int64_t cycle_id = 0, trial_id = 0;
  {
    // What a killed server leaves: a cycle without an end, a trial running.
    db::TrialStore store(config_.db);
    const auto recipe = store.recipe_by_name("belly-flat");
    ASSERT_TRUE(recipe.has_value());
    cycle_id = store.start_cycle(recipe->version_id, 5);
    trial_id = store.begin_trial(cycle_id, recipe->version_id, recipe->recipe, 0);
  }
  server_ = std::make_unique<server::PickcellServer>(config_);
  server_->start();

  const auto response = as_admin(verb::get, "/api/v1/cycles/" + std::to_string(cycle_id));
  ASSERT_EQ(response.result_int(), 200) << response.body();
  const json cycle = json_of(response);
  EXPECT_EQ(cycle["end_reason"], "aborted");
  EXPECT_EQ(cycle["end_detail"], "the server stopped during the cycle");
  ASSERT_TRUE(cycle["ended_utc"].is_string()) << cycle.dump();
  EXPECT_GE(cycle["ended_utc"].get<std::string>(), cycle["started_utc"].get<std::string>());
  EXPECT_EQ(cycle["trials"]["running"], 0);
  EXPECT_EQ(cycle["trials"]["aborted"], 1);
  EXPECT_FALSE(cycle.contains("live")) << "the restarted cell does not run it";

  const json trial = json_of(as_admin(verb::get, "/api/v1/trials/" + std::to_string(trial_id)));
  EXPECT_EQ(trial["outcome"], "aborted");
  // The restarted cell is idle and can run the next cycle.
  EXPECT_EQ(json_of(as_admin(verb::get, "/api/v1/cell"))["state"], "Idle");
}

}  // namespace
}  // namespace pickcell

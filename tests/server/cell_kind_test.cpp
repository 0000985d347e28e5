// One cell kind per server (issue 11 §1, §6): the config names the tool and
// station, recipes of another cell are refused with 409, and a PCB cell runs
// smart-cup cycles on the sim that land in the database and on the stream.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>
#include <map>
#include <set>

#include "cli_run.hpp"
#include "pickcell/core/errors.hpp"
#include "server_fixture.hpp"

namespace pickcell {
namespace {

using json = nlohmann::json;
using test::http::verb;
using ::testing::HasSubstr;

/// A smart-cup recipe as a client sends it (the contract's JSON); every
/// smart_cup field not named keeps the paper's value.
std::string smart_cup_recipe(const std::string& name, const std::string& station,
                             const std::string& direction = "haptic") {
  return json{{"name", name},
              {"product", "pcb_raw"},
              {"tool", "smart_cup"},
              {"station", station},
              {"smart_cup", {{"direction", direction}}},
              {"place", {{"position_m", {0.6, 0.3, 0.1}}, {"yaw_deg", 0}}}}
      .dump();
}

class CellKindServer : public test::ServerTest {
 protected:
  void add_recipe(const std::string& body) {
    const auto created = as_admin(verb::post, "/api/v1/recipes", body);
    ASSERT_EQ(created.result_int(), 201) << created.body();
  }
  std::size_t trial_count() {
    return json_of(as_admin(verb::get, "/api/v1/trials?limit=1000"))["trials"].size();
  }
  /// A 409 problem document of its own type and title, whose detail names the
  /// recipe's cell and this one.
  void expect_refused(const test::HttpResponse& response, const std::string& recipe_cell,
                      const std::string& this_cell) {
    EXPECT_EQ(response.result_int(), 409) << response.body();
    EXPECT_EQ(response[test::http::field::content_type], "application/problem+json");
    EXPECT_EQ(json_of(response)["title"], "Recipe is for another cell");
    EXPECT_EQ(json_of(response)["type"], "urn:pickcell:problem:recipe-for-another-cell");
    const std::string detail = json_of(response)["detail"];
    EXPECT_THAT(detail, HasSubstr("is for " + recipe_cell));
    EXPECT_THAT(detail, HasSubstr("this cell is " + this_cell));
  }
};

class PcbTableCell : public CellKindServer {
 protected:
  void adjust(server::ServerConfig& config) const override {
    config.cell = {Tool::kSmartCup, StationKind::kTable};
  }
};

class MeatCell : public CellKindServer {};

TEST_F(PcbTableCell, GetCellNamesItsKindToolAndStation) {
  const json cell = json_of(as_admin(verb::get, "/api/v1/cell"));
  EXPECT_EQ(cell["kind"], "pcb");
  EXPECT_EQ(cell["tool"], "smart_cup");
  EXPECT_EQ(cell["station"], "table");
}

TEST_F(MeatCell, GetCellNamesItsKindToolAndStation) {
  const json cell = json_of(as_admin(verb::get, "/api/v1/cell"));
  EXPECT_EQ(cell["kind"], "meat");
  EXPECT_EQ(cell["tool"], "piston_cups");
  EXPECT_EQ(cell["station"], "meat_box");
}

TEST_F(PcbTableCell, RefusesAMeatRecipeOnSelectAndStart) {
  const auto select = as_admin(verb::post, "/api/v1/cell/recipe", R"({"recipe": "belly-rolling"})");
  expect_refused(select, "a piston_cups over a meat_box", "a smart_cup over a table");
  EXPECT_THAT(json_of(select)["detail"].get<std::string>(), HasSubstr("belly-rolling"));
  expect_refused(
      as_admin(verb::post, "/api/v1/cycles", R"({"recipe": "belly-rolling", "trials": 1})"),
      "a piston_cups over a meat_box", "a smart_cup over a table");
  // Nothing was selected or started.
  const json cell = json_of(as_admin(verb::get, "/api/v1/cell"));
  EXPECT_TRUE(cell["recipe"].is_null());
  EXPECT_TRUE(cell["cycle"].is_null());
  EXPECT_EQ(cell["state"], "Idle");
}

TEST_F(PcbTableCell, RefusesASmartCupRecipeForTheBelt) {
  add_recipe(smart_cup_recipe("l2-belt", "belt"));
  expect_refused(as_admin(verb::post, "/api/v1/cycles", R"({"recipe": "l2-belt", "trials": 1})"),
                 "a smart_cup over a belt", "a smart_cup over a table");
}

TEST_F(MeatCell, RefusesAPcbRecipe) {
  add_recipe(smart_cup_recipe("l2-table", "table"));
  const auto select = as_admin(verb::post, "/api/v1/cell/recipe", R"({"recipe": "l2-table"})");
  expect_refused(select, "a smart_cup over a table", "a piston_cups over a meat_box");
  EXPECT_THAT(json_of(select)["detail"].get<std::string>(), HasSubstr("l2-table"));
  expect_refused(as_admin(verb::post, "/api/v1/cycles", R"({"recipe": "l2-table", "trials": 1})"),
                 "a smart_cup over a table", "a piston_cups over a meat_box");
}

TEST_F(PcbTableCell, RunsACycleOfSmartCupTrialsIntoTheDatabaseAndTheStream) {
  add_recipe(smart_cup_recipe("l2-table", "table"));
  const std::size_t before = trial_count();
  test::StreamClient stream(port(), token_for("viewer"));
  EXPECT_EQ(stream.next()["topic"], "hello");
  stream.subscribe({"chambers", "attempt", "capture", "trial", "state"});
  EXPECT_EQ(stream.next()["topic"], "subscribed");

  const auto started =
      as_admin(verb::post, "/api/v1/cycles", R"({"recipe": "l2-table", "trials": 5})");
  ASSERT_EQ(started.result_int(), 202) << started.body();
  const std::string cycle = std::to_string(json_of(started)["id"].get<long long>());

  std::map<std::uint64_t, std::vector<json>> attempts;  // by trial
  std::map<std::uint64_t, std::size_t> chamber_samples;
  std::set<std::uint64_t> captures;
  std::set<std::uint64_t> trials;
  std::set<std::string> states;
  while (!states.count("Complete")) {
    const json frame = stream.next();
    const std::string topic = frame["topic"];
    if (topic == "chambers") {
      ASSERT_EQ(frame["t_s"].size(), frame["vacuum_pa"].size());
      for (const json& sample : frame["vacuum_pa"]) ASSERT_EQ(sample.size(), 4u);
      chamber_samples[frame["trial"]] += frame["t_s"].size();
    } else if (topic == "attempt") {
      attempts[frame["trial"]].push_back(frame);
    } else if (topic == "capture") {
      captures.insert(frame["trial"].get<std::uint64_t>());
      EXPECT_EQ(frame["first_grasp_xy_m"].size(), 2u);
    } else if (topic == "trial") {
      trials.insert(frame["index"].get<std::uint64_t>());
    } else if (topic == "state") {
      states.insert(frame["state"]);
      ASSERT_NE(frame["state"], "Aborted");
    }
  }
  EXPECT_EQ(trials.size(), 5u);
  EXPECT_EQ(trial_count(), before + 5);
  const json cell = json_of(as_admin(verb::get, "/api/v1/cell"));
  EXPECT_EQ(cell["kind"], "pcb");
  EXPECT_EQ(cell["cycle"]["trials_done"], 5);
  EXPECT_EQ(cell["cycle"]["end"], "completed");
  const json stored = json_of(as_admin(verb::get, "/api/v1/cycles/" + cycle));
  // All five stored and none left running (how each is classified is the
  // writer's: a trial of no grasp is FL, or aborted by a meat classifier).
  EXPECT_EQ(stored["trials"]["running"], 0);
  EXPECT_EQ(stored["trials"]["completed"].get<int>() + stored["trials"]["aborted"].get<int>(), 5);

  // Every live frame belongs to one of the cycle's trials; the stream carried
  // chambers and attempts of them, attempts numbered on with their jumps.
  ASSERT_FALSE(chamber_samples.empty());
  ASSERT_FALSE(attempts.empty());
  for (const auto& [trial, n] : chamber_samples) EXPECT_TRUE(trials.count(trial)) << trial;
  for (const auto& trial : captures) EXPECT_TRUE(trials.count(trial)) << trial;
  for (const auto& [trial, list] : attempts) {
    EXPECT_TRUE(trials.count(trial)) << trial;
    for (std::size_t i = 0; i < list.size(); ++i) {
      EXPECT_EQ(list[i]["attempt"], i + 1) << "trial " << trial;
      EXPECT_EQ(list[i]["jumps"], i) << "trial " << trial;
      EXPECT_EQ(list[i]["grasp_pa"].size(), 4u);
      // Only the last attempt of a trial may hold.
      if (i + 1 < list.size()) {
        EXPECT_FALSE(list[i]["held"].get<bool>()) << "trial " << trial;
      }
    }
  }
}

TEST(CellConfig, TheCellSectionIsCheckedKeyByKey) {
  server::ServerConfig config;
  server::apply_config_json(json::parse(R"({"cell": {"tool": "smart_cup", "station": "belt"}})"),
                            config);
  EXPECT_EQ(config.cell.tool, Tool::kSmartCup);
  EXPECT_EQ(config.cell.station, StationKind::kBelt);
  EXPECT_EQ(config.cell.kind(), CellKind::kPcb);
  EXPECT_EQ(server::ServerConfig{}.cell.kind(), CellKind::kMeat);

  auto field_of = [](const char* text) {
    server::ServerConfig c;
    try {
      server::apply_config_json(json::parse(text), c);
    } catch (const InvalidInput& e) {
      return e.field();
    }
    return std::string("accepted");
  };
  EXPECT_EQ(field_of(R"({"cell": {"tool": "piston_cups", "station": "meat_box"}})"), "accepted");
  EXPECT_EQ(field_of(R"({"cell": {"tool": "gripper"}})"), "/cell/tool");
  EXPECT_EQ(field_of(R"({"cell": {"tool": 3}})"), "/cell/tool");
  EXPECT_EQ(field_of(R"({"cell": {"station": "shelf"}})"), "/cell/station");
  // A tool that cannot work over the station: the default meat box under a smart cup,
  // or the piston cups over a table.
  EXPECT_EQ(field_of(R"({"cell": {"tool": "smart_cup"}})"), "/cell/tool");
  EXPECT_EQ(field_of(R"({"cell": {"station": "table"}})"), "/cell/station");
  EXPECT_EQ(field_of(R"({"cell": {"colour": "red"}})"), "/cell/colour");
  EXPECT_EQ(field_of(R"({"cell": "pcb"})"), "/cell");
}

class CellConfigCli : public test::TempDirTest {};

TEST_F(CellConfigCli, ServeRefusesABadCellWithExit2) {
  const auto config = file("bad.json").string();
  std::ofstream(config) << R"({"cell": {"tool": "piston_cups", "station": "belt"}})";
  const auto bad =
      test::run_cli("serve --port 0 --config " + config + " --db " + file("s.db").string());
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_THAT(bad.output, HasSubstr("/cell/station"));
  EXPECT_THAT(bad.output, HasSubstr("piston_cups cannot work over a belt"));
}

}  // namespace
}  // namespace pickcell

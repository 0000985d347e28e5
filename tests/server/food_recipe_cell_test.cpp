// Food recipes in a running server: a new meat or PCB database does not get
// them (a food cell's does: food_routes_test), the catalogue keeps one a
// client posts like any other, and a meat or PCB cell refuses to select or
// start one with its 409.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "pickcell/core/food/food_recipes.hpp"
#include "pickcell/core/recipe.hpp"
#include "server_fixture.hpp"

namespace pickcell {
namespace {

using json = nlohmann::json;
using test::http::verb;
using ::testing::HasSubstr;

class FoodRecipeServer : public test::ServerTest {
 protected:
  void post(const std::string& name) {
    const auto created =
        as_admin(verb::post, "/api/v1/recipes", recipe_to_json(*food::food_recipe(name)).dump());
    ASSERT_EQ(created.result_int(), 201) << created.body();
  }
  void expect_refused(const test::HttpResponse& response, const std::string& this_cell) {
    EXPECT_EQ(response.result_int(), 409) << response.body();
    EXPECT_EQ(json_of(response)["title"], "Recipe is for another cell");
    const std::string detail = json_of(response)["detail"];
    EXPECT_THAT(detail, HasSubstr("is for a three_finger over a belt"));
    EXPECT_THAT(detail, HasSubstr("this cell is " + this_cell));
  }
  void expect_nothing_selected() {
    const json cell = json_of(as_admin(verb::get, "/api/v1/cell"));
    EXPECT_TRUE(cell["recipe"].is_null());
    EXPECT_TRUE(cell["cycle"].is_null());
  }
};

class MeatCellWithFood : public FoodRecipeServer {};
class PcbBeltCellWithFood : public FoodRecipeServer {
 protected:
  void adjust(server::ServerConfig& config) const override {
    config.cell = {Tool::kSmartCup, StationKind::kBelt};
  }
};

TEST_F(MeatCellWithFood, TheCatalogueKeepsAPostedFoodRecipeAsItIs) {
  EXPECT_EQ(as_admin(verb::get, "/api/v1/recipes/burger-belt-two").result_int(), 404);
  post("burger-belt-two");
  const json stored = json_of(as_admin(verb::get, "/api/v1/recipes/burger-belt-two"));
  ASSERT_TRUE(stored.contains("recipe")) << stored.dump();
  const Recipe back = recipe_from_json(stored["recipe"]);
  EXPECT_EQ(recipe_to_json(back), recipe_to_json(*food::food_recipe("burger-belt-two")));
  Recipe mine = *food::food_recipe("fillet-belt-one");
  mine.name = "fillet-slow";
  mine.food.speed_fraction = 0.5;
  const auto created = as_admin(verb::post, "/api/v1/recipes", recipe_to_json(mine).dump());
  ASSERT_EQ(created.result_int(), 201) << created.body();
  const json read = json_of(as_admin(verb::get, "/api/v1/recipes/fillet-slow"));
  EXPECT_DOUBLE_EQ(read["recipe"]["food"]["speed_fraction"].get<double>(), 0.5);
}

TEST_F(MeatCellWithFood, RefusesAFoodRecipeOnSelectAndStart) {
  post("burger-belt-one");
  expect_refused(as_admin(verb::post, "/api/v1/cell/recipe", R"({"recipe": "burger-belt-one"})"),
                 "a piston_cups over a meat_box");
  expect_refused(
      as_admin(verb::post, "/api/v1/cycles", R"({"recipe": "burger-belt-one", "trials": 1})"),
      "a piston_cups over a meat_box");
  expect_nothing_selected();
}

TEST_F(PcbBeltCellWithFood, RefusesAFoodRecipeThoughBothWorkOverABelt) {
  post("trapezoid-belt-one");
  expect_refused(
      as_admin(verb::post, "/api/v1/cycles", R"({"recipe": "trapezoid-belt-one", "trials": 1})"),
      "a smart_cup over a belt");
  expect_nothing_selected();
}

}  // namespace
}  // namespace pickcell

// Food recipes (tool three_finger over a belt): their section read and
// written field by field, refused where it does not belong, and the shipped
// files the built-in recipes.

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "../recipe_refusal.hpp"
#include "pickcell/core/errors.hpp"
#include "pickcell/core/food/food_recipes.hpp"
#include "pickcell/core/recipe.hpp"
#include "pickcell/core/recipe_library.hpp"

namespace pickcell {
namespace {

using json = nlohmann::json;

using test::refused_at;

json food_json() {
  return json::parse(R"({"name": "f", "tool": "three_finger", "station": "belt",
                         "food": {"product": "trapezoid"}})");
}

TEST(FoodRecipe, ASectionWithOnlyTheProductTakesThatProductsGripperAndMechanics) {
  const Recipe r = recipe_from_json(food_json());
  EXPECT_EQ(r.kind(), CellKind::kFood);
  EXPECT_EQ(r.product, ProductKind::kOther);
  const food::FoodCellParams standard = food::standard_food_params(food::FoodProduct::kTrapezoid);
  EXPECT_EQ(r.food.product, food::FoodProduct::kTrapezoid);
  EXPECT_DOUBLE_EQ(r.food.gripper.ring_radius_m, standard.gripper.ring_radius_m);
  EXPECT_DOUBLE_EQ(r.food.mechanics.vulnerability_n, standard.mechanics.vulnerability_n);
  EXPECT_EQ(r.food.level, food::CommandLevel::kOperational);
  EXPECT_EQ(strategy_label(r), "fixed-one");
}

TEST(FoodRecipe, EveryFieldReadsAndRoundTrips) {
  json j = food_json();
  j["food"]["level"] = "primitive";
  j["food"]["handling"] = "two";
  j["food"]["grasp"] = "adaptive";
  j["food"]["gripper"] = {{"ring_radius_m", 0.04}, {"ring_inner_tol_m", 0.008}, {"friction", 0.9}};
  j["food"]["mechanics"] = {{"vulnerability_n", 9.5}};
  j["food"]["reject_size_deviation"] = 0.05;
  const Recipe r = recipe_from_json(j);
  EXPECT_EQ(r.food.level, food::CommandLevel::kPrimitive);
  EXPECT_EQ(r.food.handling, food::Handling::kTwoByTwo);
  EXPECT_EQ(r.food.grasp, food::GraspMode::kAdaptive);
  EXPECT_DOUBLE_EQ(r.food.gripper.ring_radius_m, 0.04);
  EXPECT_DOUBLE_EQ(r.food.gripper.ring_inner_tol_m, 0.008);
  EXPECT_DOUBLE_EQ(r.food.gripper.friction, 0.9);
  EXPECT_DOUBLE_EQ(r.food.mechanics.vulnerability_n, 9.5);
  EXPECT_DOUBLE_EQ(r.food.reject_size_deviation, 0.05);
  const json back = recipe_to_json(r);
  EXPECT_FALSE(back.contains("smart_cup"));
  EXPECT_FALSE(back.contains("gripper"));
  EXPECT_FALSE(back.contains("strategy"));
  EXPECT_EQ(recipe_to_json(recipe_from_json(back)), back);
}

TEST(FoodRecipe, BadValuesAreRefusedAtTheirPointer) {
  const auto with = [](const std::string& pointer, const json& v) {
    json j = food_json();
    j[json::json_pointer(pointer)] = v;
    return j;
  };
  EXPECT_EQ(refused_at(with("/food/product", "pizza")), "/food/product");
  EXPECT_EQ(refused_at(with("/food/product", 3)), "/food/product");
  EXPECT_EQ(refused_at(with("/food/level", "val")), "/food/level");
  EXPECT_EQ(refused_at(with("/food/handling", "three")), "/food/handling");
  EXPECT_EQ(refused_at(with("/food/grasp", true)), "/food/grasp");
  EXPECT_EQ(refused_at(with("/food/gripper/friction", 0.0)), "/food/gripper/friction");
  EXPECT_EQ(refused_at(with("/food/gripper/ring_radius_m", "wide")), "/food/gripper/ring_radius_m");
  EXPECT_EQ(refused_at(with("/food/mechanics/vulnerability_n", -1)),
            "/food/mechanics/vulnerability_n");
  EXPECT_EQ(refused_at(with("/food/speed_fraction", 2.0)), "/food/speed_fraction");
  EXPECT_EQ(refused_at(with("/food/colour", "red")), "/food/colour");
  // The inner tolerance must stay below the ring: the gripper's own rule.
  json tight = food_json();
  tight["food"]["gripper"] = {{"ring_radius_m", 0.01}, {"ring_inner_tol_m", 0.02}};
  EXPECT_EQ(refused_at(tight), "/food/gripper/ring_inner_tol_m");
}

TEST(FoodRecipe, SectionsAndStationsOfOtherKindsAreRefused) {
  json meat_in_food = food_json();
  meat_in_food["rolling"] = json::object();
  EXPECT_EQ(refused_at(meat_in_food), "/rolling");
  json cup_in_food = food_json();
  cup_in_food["smart_cup"] = json::object();
  EXPECT_EQ(refused_at(cup_in_food), "/smart_cup");
  EXPECT_EQ(refused_at(json::parse(R"({"name": "m", "food": {}})")), "/food");
  json on_table = food_json();
  on_table["station"] = "table";
  EXPECT_EQ(refused_at(on_table), "/station");
  json a_belly = food_json();
  a_belly["product"] = "belly";
  EXPECT_EQ(refused_at(a_belly), "/product");
}

// The shipped files data/recipes/*-belt-*.json (of the three fingers) are the
// food recipes `pickcell sim` knows by name; a new database does not get them
// until the server runs a food cell.
TEST(FoodRecipe, TheShippedFoodFilesAreTheBuiltInRecipes) {
  int files = 0;
  for (const auto& entry :
       std::filesystem::directory_iterator(std::string(PICKCELL_SOURCE_DIR) + "/data/recipes")) {
    std::ifstream in(entry.path());
    const json j = json::parse(in);
    if (j.value("tool", "") != "three_finger") continue;
    const Recipe file = recipe_from_json(j);
    const std::string name = entry.path().stem().string();
    const auto shipped = food::food_recipe(name);
    ASSERT_TRUE(shipped.has_value()) << name;
    EXPECT_EQ(recipe_to_json(file), recipe_to_json(*shipped)) << name;
    ++files;
  }
  EXPECT_EQ(files, 7);
  EXPECT_EQ(food::food_recipes().size(), 7u);
  for (const Recipe& r : food::food_recipes()) {
    EXPECT_EQ(r.kind(), CellKind::kFood);
    EXPECT_FALSE(builtin_recipe(r.name).has_value()) << r.name;
  }
  EXPECT_EQ(food::food_recipe("burger-belt-one-primitive")->food.level,
            food::CommandLevel::kPrimitive);
  EXPECT_EQ(food::food_recipe("burger-belt-two")->food.handling, food::Handling::kTwoByTwo);
  EXPECT_FALSE(food::food_recipe("burger").has_value());
  const auto adaptive = food::food_recipe("burger-belt-adaptive");
  ASSERT_TRUE(adaptive.has_value());
  EXPECT_EQ(adaptive->food.grasp, food::GraspMode::kAdaptive);
  EXPECT_EQ(food::food_recipe("burger-belt-one")->food.grasp, food::GraspMode::kFixed);
  EXPECT_GT(adaptive->food.reject_size_deviation,
            food::food_recipe("burger-belt-one")->food.reject_size_deviation);
}

}  // namespace
}  // namespace pickcell

#include "pickcell/core/food/food_recipes.hpp"

#include <string>

namespace pickcell::food {
namespace {

Recipe food_recipe(std::string name, FoodProduct product, Handling handling,
                   CommandLevel level = CommandLevel::kOperational) {
  Recipe r;
  r.name = std::move(name);
  r.tool = Tool::kThreeFinger;
  r.station = StationKind::kBelt;
  r.product = ProductKind::kOther;
  r.food = standard_food_params(product);
  r.food.handling = handling;
  r.food.level = level;
  return r;
}

/// The burger one by one with the adaptive grasp (adaptive_grasp.hpp): it
/// takes the size deviation out of the imbalance, so the rejection limit is
/// looser than the paper's 7%. At 12% a batch of burgers 10% narrow fails no
/// more often than the fixed vector's at 7% and rejects a tenth as many
/// (food_batch_test; `pickcell sim --recipe burger-belt-adaptive`).
Recipe adaptive_burgers() {
  Recipe r = food_recipe("burger-belt-adaptive", FoodProduct::kBurger, Handling::kOneByOne);
  r.food.grasp = GraspMode::kAdaptive;
  r.food.reject_size_deviation = 0.12;
  return r;
}

}  // namespace

std::vector<Recipe> food_recipes() {
  return {
      food_recipe("burger-belt-one", FoodProduct::kBurger, Handling::kOneByOne),
      food_recipe("burger-belt-two", FoodProduct::kBurger, Handling::kTwoByTwo),
      food_recipe("trapezoid-belt-one", FoodProduct::kTrapezoid, Handling::kOneByOne),
      food_recipe("fillet-belt-one", FoodProduct::kFillet, Handling::kOneByOne),
      food_recipe("burger-belt-one-primitive", FoodProduct::kBurger, Handling::kOneByOne,
                  CommandLevel::kPrimitive),
      food_recipe("burger-belt-one-intermediate", FoodProduct::kBurger, Handling::kOneByOne,
                  CommandLevel::kIntermediate),
      adaptive_burgers(),
  };
}

std::optional<Recipe> food_recipe(std::string_view name) {
  for (Recipe& r : food_recipes())
    if (r.name == name) return std::move(r);
  return std::nullopt;
}

}  // namespace pickcell::food

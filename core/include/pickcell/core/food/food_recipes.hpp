#pragma once
// The food cell's shipped recipes (data/recipes/*-belt-*.json): the burger
// one by one and two by two, the trapezoidal fish portion, the fillet, and
// the burger at the primitive and intermediate command levels (the
// operational level is the default), and the burger with the adaptive grasp.
//
// They are not among the built-in recipes a new database gets
// (recipe_library.hpp) until the server runs a food cell: `pickcell sim`
// finds them by name here, and a client may post them.

#include <optional>
#include <string_view>
#include <vector>

#include "pickcell/core/recipe.hpp"

namespace pickcell::food {

std::vector<Recipe> food_recipes();

/// The shipped food recipe of that name.
std::optional<Recipe> food_recipe(std::string_view name);

}  // namespace pickcell::food

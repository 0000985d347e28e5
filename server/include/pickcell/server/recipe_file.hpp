#pragma once
// Recipes stored as JSON files.

#include <filesystem>
#include <string>

#include "pickcell/core/recipe.hpp"

namespace pickcell {

/// Reads and validates a recipe file. Throws IoError when unreadable and
/// InvalidInput (naming the field) for malformed JSON or a bad recipe.
Recipe read_recipe_file(const std::filesystem::path& path);

/// A built-in recipe by name, or else a recipe file. Throws InvalidInput naming
/// the built-in recipes when it is neither.
Recipe load_recipe(const std::string& name_or_file);

}  // namespace pickcell

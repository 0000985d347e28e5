#pragma once
// Recipes stored as JSON files.

#include <filesystem>

#include "pickcell/core/recipe.hpp"

namespace pickcell {

/// Reads and validates a recipe file. Throws IoError when unreadable and
/// InvalidInput (naming the field) for malformed JSON or a bad recipe.
Recipe read_recipe_file(const std::filesystem::path& path);

}  // namespace pickcell

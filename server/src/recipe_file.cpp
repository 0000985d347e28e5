#include "pickcell/server/recipe_file.hpp"

#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "pickcell/core/errors.hpp"
#include "pickcell/core/recipe_library.hpp"

namespace pickcell {

Recipe read_recipe_file(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) throw IoError(path.string() + ": cannot open the recipe file");
  std::stringstream text;
  text << in.rdbuf();
  nlohmann::json json;
  try {
    json = nlohmann::json::parse(text.str());
  } catch (const nlohmann::json::parse_error& e) {
    throw InvalidInput(path.string() + ": not valid JSON (" + e.what() + ")");
  }
  try {
    return recipe_from_json(json);
  } catch (const InvalidInput& e) {
    throw InvalidInput(path.string() + ": " + e.what(), e.field());
  }
}

Recipe load_recipe(const std::string& name_or_file) {
  if (auto builtin = builtin_recipe(name_or_file)) return *builtin;
  if (std::filesystem::exists(name_or_file)) return read_recipe_file(name_or_file);
  std::string names;
  for (const Recipe& r : builtin_recipes()) names += (names.empty() ? "" : ", ") + r.name;
  throw InvalidInput("recipe \"" + name_or_file + "\" is neither a file nor one of " + names);
}

}  // namespace pickcell

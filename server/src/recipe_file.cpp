#include "pickcell/server/recipe_file.hpp"

#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "pickcell/core/errors.hpp"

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

}  // namespace pickcell

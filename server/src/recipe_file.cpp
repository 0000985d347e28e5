#include "pickcell/server/recipe_file.hpp"

#include <fstream>
#include <nlohmann/json.hpp>

#include "pickcell/core/errors.hpp"
#include "pickcell/core/json_input.hpp"
#include "pickcell/core/recipe_library.hpp"

namespace pickcell {

Recipe read_recipe_file(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw IoError(path.string() + ": cannot open the recipe file");
  // One byte past the limit is enough to know the file is too long.
  const JsonLimits limits;
  std::string text(limits.max_bytes + 1, '\0');
  in.read(text.data(), static_cast<std::streamsize>(text.size()));
  text.resize(static_cast<std::size_t>(in.gcount()));
  try {
    return recipe_from_json(parse_json_input(text, "the recipe file", limits));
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

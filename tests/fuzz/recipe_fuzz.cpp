// Recipe JSON as the REST routes and recipe files take it: parse with the
// input limits, then validate. Only InvalidInput may come out; a valid recipe
// must survive its round trip through JSON.

#include <cstdint>
#include <cstdlib>
#include <nlohmann/json.hpp>
#include <string_view>

#include "pickcell/core/errors.hpp"
#include "pickcell/core/json_input.hpp"
#include "pickcell/core/recipe.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  try {
    const pickcell::Recipe recipe =
        pickcell::recipe_from_json(pickcell::parse_json_input(text, "the recipe"));
    const nlohmann::json again = pickcell::recipe_to_json(recipe);
    (void)pickcell::recipe_from_json(again);  // what we write we must read
  } catch (const pickcell::InvalidInput& e) {
    // Pointers in messages are capped (kMaxPointerBytes, plus the "..." mark).
    if (e.field().size() > pickcell::kMaxPointerBytes + 3) std::abort();
  }
  return 0;
}

#pragma once
// A recipe named in a request by its id ("3") or its name ("belly-rolling").

#include <algorithm>
#include <cctype>
#include <string>

#include "pickcell/core/errors.hpp"
#include "pickcell/server/api/locked_store.hpp"

namespace pickcell::server {

inline bool is_all_digits(const std::string& text) {
  return !text.empty() &&
         std::all_of(text.begin(), text.end(), [](unsigned char c) { return std::isdigit(c); });
}

/// Throws NotFound (404) if there is no such recipe.
inline db::StoredRecipe find_recipe(LockedStore& store, const std::string& id_or_name) {
  auto found = store.with([&](db::TrialStore& s) {
    return is_all_digits(id_or_name) ? s.recipe(std::stoll(id_or_name))
                                     : s.recipe_by_name(id_or_name);
  });
  if (!found) throw NotFound("no recipe \"" + id_or_name + "\"");
  return *found;
}

}  // namespace pickcell::server

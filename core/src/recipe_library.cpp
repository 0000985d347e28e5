#include "pickcell/core/recipe_library.hpp"

namespace pickcell {
namespace {

Recipe make(std::string name, ProductKind product, Strategy strategy) {
  Recipe r;
  r.name = std::move(name);
  r.product = product;
  r.strategy = strategy;
  return r;
}

}  // namespace

const std::vector<Recipe>& builtin_recipes() {
  static const std::vector<Recipe> recipes = [] {
    std::vector<Recipe> list;
    list.push_back(make("belly-flat", ProductKind::kBelly, Strategy::kFlat));
    list.push_back(make("belly-rolling", ProductKind::kBelly, Strategy::kRolling));
    // The meat paper's future work: after a failed attach, release and grasp
    // again (regrasp_policy.hpp says what each retry changes and why).
    Recipe flat_regrasp = make("belly-flat-regrasp", ProductKind::kBelly, Strategy::kFlat);
    flat_regrasp.regrasp.max_attempts = 3;
    flat_regrasp.regrasp.retry_strategy = Strategy::kRolling;
    list.push_back(flat_regrasp);
    Recipe rolling_regrasp = make("belly-rolling-regrasp", ProductKind::kBelly, Strategy::kRolling);
    rolling_regrasp.regrasp.max_attempts = 3;
    rolling_regrasp.regrasp.inward_step_m = 0.01;
    list.push_back(rolling_regrasp);
    list.push_back(make("belly-skin-rolling", ProductKind::kBellySkin, Strategy::kRolling));
    // Loins are narrow (about 130 mm): smaller cups, closer together.
    Recipe loin = make("loin-rolling", ProductKind::kLoin, Strategy::kRolling);
    loin.gripper.cup.major_axis_m = 0.09;
    loin.gripper.cup.minor_axis_m = 0.08;
    loin.gripper.spacing_m = 0.15;
    list.push_back(loin);
    Recipe back = make("back-rolling", ProductKind::kBack, Strategy::kRolling);
    back.gripper.spacing_m = 0.14;
    list.push_back(back);
    for (const Recipe& r : list) validate(r);
    return list;
  }();
  return recipes;
}

std::optional<Recipe> builtin_recipe(std::string_view name) {
  for (const Recipe& r : builtin_recipes()) {
    if (r.name == name) return r;
  }
  return std::nullopt;
}

}  // namespace pickcell

#include "pickcell/core/meat/regrasp_policy.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace pickcell {
namespace {

/// The top of the recipe's margin range (recipe.cpp): a margin past it would
/// not validate.
constexpr double kMaxMargin_m = 0.10;

std::string whole_kpa(double pa) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.0f kPa", pa / 1000.0);
  return buffer;
}

std::string whole_mm(double m) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.0f mm", m * 1000.0);
  return buffer;
}

}  // namespace

RegraspDecision decide_regrasp(const std::vector<float>& latest_vacuum_pa, double hold_pa,
                               int attempt, const RegraspParams& params, bool stop_requested) {
  RegraspDecision decision;
  for (std::size_t c = 0; c < latest_vacuum_pa.size(); ++c) {
    if (!(latest_vacuum_pa[c] >= hold_pa)) decision.failed_cups.push_back(static_cast<int>(c));
  }
  if (decision.failed_cups.empty()) return decision;
  for (std::size_t i = 0; i < decision.failed_cups.size(); ++i) {
    const auto c = static_cast<std::size_t>(decision.failed_cups[i]);
    decision.reason += (i == 0 ? "cup " : ", cup ") + std::to_string(c + 1) + " at " +
                       whole_kpa(latest_vacuum_pa[c]);
  }
  decision.reason += " below the " + whole_kpa(hold_pa) + " hold level at the end of the attach";
  decision.regrasp = !stop_requested && attempt < params.max_attempts;
  return decision;
}

Recipe recipe_for_attempt(const Recipe& recipe, int attempt) {
  Recipe next = recipe;
  if (attempt <= 1) return next;
  if (recipe.regrasp.retry_strategy) next.strategy = *recipe.regrasp.retry_strategy;
  next.rolling.margin_m = std::min(
      kMaxMargin_m, recipe.rolling.margin_m + (attempt - 1) * recipe.regrasp.inward_step_m);
  return next;
}

std::string describe_attempt_change(const Recipe& recipe, int attempt) {
  const Recipe next = recipe_for_attempt(recipe, attempt);
  std::string change;
  if (next.strategy != recipe.strategy) {
    change = std::string(to_string(recipe.strategy)) + " grasp retried as a " +
             std::string(to_string(next.strategy)) +
             (next.strategy == Strategy::kRolling ? " lift" : " grasp");
  }
  if (next.strategy == Strategy::kRolling && next.rolling.margin_m != recipe.rolling.margin_m) {
    change += (change.empty() ? "" : "; ") + std::string("edge margin ") +
              whole_mm(recipe.rolling.margin_m) + " -> " + whole_mm(next.rolling.margin_m) +
              " (cups moved inward)";
  }
  return change;
}

}  // namespace pickcell

#pragma once
// The food part of a trial in its table, food_trials (v11; db/SCHEMA.md).
// Private to db/; the callers own the transaction.

#include <cstdint>
#include <optional>

#include "pickcell/core/cycle/food_trial_record.hpp"
#include "statement_cache.hpp"

namespace pickcell::db {

/// The finished food trial's row, replacing any it had.
void write_food(StatementCache& statements, std::int64_t trial_id, const FoodTrialRecord& food);

/// The stored row, none when the trial has none (every meat and pcb trial).
std::optional<FoodTrialRecord> read_food(StatementCache& statements, std::int64_t trial_id);

}  // namespace pickcell::db

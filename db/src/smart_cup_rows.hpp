#pragma once
// The smart-cup (pcb) part of a trial in its tables: smart_cup_trials,
// smart_cup_attempts, chamber_traces and chamber_chunks (v10; db/SCHEMA.md).
// Private to db/; the callers own the transaction.

#include <cstdint>
#include <optional>
#include <vector>

#include "pickcell/core/pcb/smart_cup_params.hpp"
#include "pickcell/core/pcb/smart_cup_trial.hpp"
#include "pickcell/db/trial_store.hpp"
#include "statement_cache.hpp"

namespace pickcell::db {

/// The recipe numbers a pcb trial runs with, kept when it begins: what the
/// console draws the hold level and noise threshold from.
void insert_smart_cup_params(StatementCache& statements, std::int64_t trial_id,
                             const pcb::SmartCupParams& params);

/// The finished trial's part: its row (kept params stay), its attempts and its
/// chamber trace, replacing whatever the running trial had.
void write_smart_cup(StatementCache& statements, std::int64_t trial_id,
                     const pcb::SmartCupTrial& trial);

/// Chamber samples of a running trial, one chunk.
void append_chamber_chunk(StatementCache& statements, std::int64_t trial_id,
                          const std::vector<pcb::ChamberSample>& samples);

/// A trial cut short by a crash: its chunks become its chamber trace.
void chamber_chunks_to_trace(StatementCache& statements, std::int64_t trial_id);

/// The stored part of a trial, none when it has no row (every meat trial);
/// its chamber trace only when `with` reads traces.
std::optional<StoredSmartCup> read_smart_cup(StatementCache& statements, std::int64_t trial_id,
                                             TrialTraces with);

}  // namespace pickcell::db

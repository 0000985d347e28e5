#pragma once
// The SQLite trial store: recipes with immutable versions, cycles, trials with
// their outcome and analytics, per-cup traces and phase events. WAL journal,
// synchronous FULL, foreign keys on; the schema migrates forward at open.

#include <SQLiteCpp/Database.h>
#include <SQLiteCpp/Statement.h>

#include <cstdint>
#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "pickcell/core/cycle/trial_record.hpp"
#include "pickcell/core/meat/trial_classifier.hpp"
#include "pickcell/core/plant/oee.hpp"
#include "pickcell/core/recipe.hpp"
#include "pickcell/db/food_store.hpp"
#include "pickcell/db/wilson.hpp"

namespace pickcell::db {

class StatementCache;

/// The schema version this build writes; open() upgrades older files to it.
inline constexpr int kSchemaVersion = 12;

/// One group of the failure-rate table (Table I of the meat paper).
struct StatsRow {
  std::string group;
  std::string kind = "meat";  ///< the cell kind of the group's trials (v10; rows never mix kinds)
  long trials = 0;
  long s = 0, fl = 0, fm = 0, fml = 0;
  RateInterval failure, fl_rate, fm_rate, fml_rate;
  /// Trials by the number of attempts they took (1 without regrasp), and of
  /// those the successful ones: success after k attempts is the sum of
  /// `succeeded_after[j]` for j <= k over `trials`.
  std::map<int, long> attempts;
  std::map<int, long> succeeded_after;
  double mean_attempts() const;
  /// The share of trials that succeeded within `k` attempts, with its interval.
  RateInterval success_within(int k) const;
};

/// Which trials a listing returns. Empty fields do not filter.
struct TrialFilter {
  std::string from_utc;  ///< inclusive, ISO-8601 (a prefix like "2026-12-14" works)
  std::string to_utc;    ///< exclusive
  std::string recipe;
  std::string strategy;
  std::string outcome;
  std::string kind;  ///< "meat" or "pcb"
};

/// One trial in a listing.
struct TrialSummary {
  std::int64_t id = 0;
  std::int64_t cycle_id = 0;
  std::int64_t trial_index = 0;
  std::string recipe, strategy, product, started_utc, ended_utc, state, outcome, reason;
  double duration_s = 0.0;
  int attempts = 1;           ///< grasp attempts; the outcome is the last one's
  std::string kind = "meat";  ///< the cell kind (v10; every trial before was meat)
  std::optional<int> jumps;   ///< a pcb trial's jumps, once it is written
};

/// A page of trials, newest first; `next_before_id` continues the listing.
struct TrialPage {
  std::vector<TrialSummary> trials;
  std::optional<std::int64_t> next_before_id;
};

/// One cup's stored trace.
struct StoredTrace {
  int cup = 0;
  double sample_rate_hz = 0.0;
  double start_s = 0.0;
  std::vector<float> vacuum_pa;
};

/// A trial's stored payload trace (the load cell under the tool), v7 on.
struct StoredPayload {
  double sample_rate_hz = 0.0;
  double start_s = 0.0;
  std::vector<float> mass_kg;
};

/// An attempt a trial gave up (a regrasp followed), v9 on.
struct StoredAttempt {
  int attempt = 1;
  std::string strategy;
  double start_s = 0.0;
  double end_s = 0.0;
  std::vector<int> failed_cups;  ///< 0-based, like StoredTrace::cup
  std::vector<double> attach_vacuum_pa;
  std::string reason;
  std::string next_change;
  std::string plan_json;
  std::vector<PhaseMarker> events;
  std::vector<StoredTrace> traces;
};

/// A smart-cup trial's own part (v10), with the recipe numbers it ran with.
struct StoredSmartCup {
  pcb::SmartCupTrial trial;  ///< jumps, outline, first grasp point, attempts, chamber trace
  std::string station;       ///< "table" or "belt"; empty when the recipe's was not stored
  std::optional<double> hold_vacuum_pa;
  std::optional<double> noise_threshold_pa;
};

/// One trial with everything stored about it.
struct TrialDetail {
  TrialSummary summary;
  std::string plan_json;
  std::string analytics_json;
  Points cloud_preview;                  ///< a strided sample of the captured cloud (base frame)
  std::vector<PhaseMarker> events;       ///< the final attempt's
  std::vector<StoredTrace> traces;       ///< the final attempt's
  std::optional<StoredPayload> payload;  ///< none for trials stored before v7
  std::vector<StoredAttempt> released_attempts;  ///< oldest first; empty with one attempt
  std::optional<double> plan_time_s;             ///< wall-clock planning time, where recorded
  std::optional<StoredSmartCup> smart_cup;       ///< a pcb trial's; none for meat trials
  std::optional<FoodTrialRecord> food;           ///< a food trial's (v11)
};

/// Whether a trial read decodes its sampled signals (the cup, payload and
/// chamber traces, and the released attempts' cup traces): a plant record
/// leaves them in the cell, and they are most of what a read costs.
enum class TrialTraces { kRead, kSkip };

/// Which stored trials are classified again: UTC days inclusive and a recipe
/// name; empty fields do not filter.
struct TrialSelection {
  std::string from_day;
  std::string to_day;
  std::string recipe;
};

/// A stored trial's signals, rebuilt into the record the cycle made, with what
/// its classification said when it was written.
struct StoredSignals {
  std::int64_t id = 0;
  std::int64_t recipe_version_id = 0;
  std::string recipe, started_utc, outcome, reason;
  bool has_payload = false;  ///< trials stored before v7 have no payload trace
  TrialRecord record;
};

/// A new verdict for a stored trial.
struct Reclassified {
  std::int64_t id = 0;
  Classification verdict;
};

/// How stats are grouped.
enum class StatsGroup { kStrategy, kRecipe, kProduct, kDay, kKind };
StatsGroup stats_group_from_string(const std::string& text);  ///< throws InvalidInput

/// A stored recipe: its latest version, or one version of its history.
struct StoredRecipe {
  std::int64_t id = 0;          ///< the recipe, the same across its versions
  std::int64_t version_id = 0;  ///< the version row trials refer to
  int version = 0;
  std::string created_utc;  ///< when this version was saved
  Recipe recipe;
};

/// A cycle and what its trials did so far.
struct CycleInfo {
  std::int64_t id = 0;
  std::int64_t recipe_id = 0;
  std::string recipe;
  int recipe_version = 0;
  int requested_trials = 0;
  std::string started_utc, ended_utc, end_reason;  ///< ended_* empty while it runs
  std::string end_detail;  ///< why it ended, in words, when end_reason needs more
  long running = 0, completed = 0, aborted = 0;
  long s = 0, fl = 0, fm = 0, fml = 0;
};

/// Limits a plant may put on the trial file.
struct StoreLimits {
  /// Largest size of the database file; 0 for no limit beyond the disk. A
  /// write past it fails as a full disk would.
  std::int64_t max_size_bytes = 0;
  /// Unsent rows the MQTT outbox may hold (plant_store.cpp); 0: no outbox
  /// (no broker configured). Past it a trial is stored without a row, and
  /// counted (TrialStore::outbox_refused).
  std::int64_t outbox_max_rows = 0;
};

/// A trial waiting in the MQTT outbox, oldest first.
struct OutboxEntry {
  std::int64_t id = 0;
  std::int64_t trial_id = 0;
};

/// What opening a store does about trials a crash left running.
enum class Recovery {
  kNone,              ///< leave them: a live cell may be running one (queries, the CLI, users)
  kAbortInterrupted,  ///< mark them aborted with their partial traces, and end their cycles
                      ///< as aborted: the trial writer, at start
};

/// The store. Not thread-safe: one writer thread owns it. Every write is one
/// transaction: a failed write (full disk, read-only file) throws IoError and
/// leaves the file as it was before the write.
class TrialStore {
 public:
  /// Opens (creating if needed) and migrates. Throws IoError for a file that is
  /// not a database or cannot be opened, CorruptDatabase (an IoError) for one
  /// that fails quick_check, before writing anything to it, and InvalidInput
  /// for a newer schema.
  /// Only the process that writes trials (its TrialWriter) opens with
  /// kAbortInterrupted: a second opener must not end a live cell's trial.
  explicit TrialStore(const std::filesystem::path& path, StoreLimits limits = {},
                      Recovery recovery = Recovery::kNone);
  ~TrialStore();
  TrialStore(const TrialStore&) = delete;
  TrialStore& operator=(const TrialStore&) = delete;

  int schema_version();

  /// Saves a recipe; a changed recipe becomes a new version. Returns the id of
  /// the version row that matches it.
  std::int64_t save_recipe(const Recipe& recipe);
  /// Every recipe that is not deleted, at its latest version, by name.
  std::vector<StoredRecipe> recipes();
  /// The latest version of a recipe that is not deleted.
  std::optional<StoredRecipe> recipe(std::int64_t id);
  std::optional<StoredRecipe> recipe_by_name(const std::string& name);
  /// Every version of a recipe, oldest first (deleted recipes too: trials name them).
  std::vector<StoredRecipe> recipe_versions(std::int64_t id);
  /// Hides a recipe from the catalogue; its versions stay for the trials that
  /// ran them, and saving the name again brings it back. False if there is none.
  bool delete_recipe(std::int64_t id);

  std::optional<CycleInfo> cycle(std::int64_t id);

  std::int64_t start_cycle(std::int64_t recipe_version_id, int requested_trials);
  void end_cycle(std::int64_t cycle_id, const std::string& reason);

  /// Marks a trial as running (so a crash leaves a trace of it); returns its id.
  /// The row takes the recipe's kind and strategy_label(); a smart-cup
  /// recipe's station, hold level and noise threshold are kept with it.
  /// `started_utc`: when the cycle began the trial (the writer passes the
  /// time it was queued, not the time it is written); empty: now.
  std::int64_t begin_trial(std::int64_t cycle_id, std::int64_t recipe_version_id,
                           const Recipe& recipe, std::uint64_t index,
                           const std::string& started_utc = {});
  /// Writes the finished trial, its traces and events in one transaction; a
  /// pcb record (kind kPcb) also its jumps, attempts and chamber trace.
  void complete_trial(std::int64_t trial_id, const TrialRecord& record,
                      const Classification& verdict, const TrialAnalytics& analytics);
  /// begin_trial and complete_trial in one transaction, for a trial that had
  /// ended before its start was written (the writer found both waiting: a
  /// fast sim's): one commit, one fsync, instead of two. `started_utc` is
  /// when it began. Returns its id.
  std::int64_t store_trial(std::int64_t cycle_id, std::int64_t recipe_version_id,
                           const Recipe& recipe, std::uint64_t index,
                           const std::string& started_utc, const TrialRecord& record,
                           const Classification& verdict, const TrialAnalytics& analytics);

  /// Stores samples of a running trial as they arrive (one transaction).
  void append_samples(std::int64_t trial_id, const std::vector<VacuumSample>& samples);
  /// The same for a smart-cup trial's chamber samples.
  void append_chamber_samples(std::int64_t trial_id,
                              const std::vector<pcb::ChamberSample>& samples);
  /// Trials left running by a crash become aborted, keeping the samples they
  /// had as their traces, and cycles left open end as aborted (end_detail: the
  /// server stopped), in one transaction; returns how many trials.
  int abort_interrupted_trials();

  /// The failure-rate table, from the outcome counts kept with every trial,
  /// over the UTC days from `from_day` to `to_day` inclusive ("2026-12-14";
  /// empty: no bound), of one cell kind ("meat", "pcb"; empty: every kind).
  /// A group holds one kind: a day with meat and pcb trials is two rows.
  std::vector<StatsRow> stats(StatsGroup group, const std::string& from_day = "",
                              const std::string& to_day = "", const std::string& kind = "");
  /// Trials matching the filter, newest first, at most `limit`, before the id
  /// the previous page ended at (keyset pagination: stable while trials arrive).
  TrialPage list_trials(const TrialFilter& filter, std::optional<std::int64_t> before_id,
                        int limit);
  /// One trial with its events, and its traces unless `traces` skips them
  /// (then `traces`, `payload`, the smart cup's `chambers` and the released
  /// attempts' `traces` are empty), if it exists.
  std::optional<TrialDetail> trial(std::int64_t id, TrialTraces traces = TrialTraces::kRead);
  /// Recounts the outcome counts from the trials (after a bulk import).
  void rebuild_outcome_counts();

  /// Ids of the completed meat trials of a selection, oldest first (what the
  /// meat classifier can judge again from the cup traces).
  std::vector<std::int64_t> completed_trial_ids(const TrialSelection& selection);
  /// Ids of the completed pcb (smart-cup) trials of a selection, oldest first
  /// (what the smart-cup classifier judges again from attempts, chamber trace
  /// and payload; trial_signals() reads them).
  std::vector<std::int64_t> completed_smart_cup_trial_ids(const TrialSelection& selection);
  /// A stored trial's traces, payload, phases and expected mass as a record.
  std::optional<StoredSignals> trial_signals(std::int64_t id);
  /// The recipe of one version row (what a trial ran); throws NotFound.
  Recipe recipe_version(std::int64_t version_id);
  /// Writes new verdicts (outcome, reason, confidence, failed cup) and the
  /// outcome counts they change, all in one transaction.
  void write_reclassified(const std::vector<Reclassified>& verdicts);
  /// All completed trials as CSV (header first).
  std::string export_csv();
  long count_trials(const std::string& state = "");

  // The food cell (food_rows.cpp, v11).
  /// A product that did not become a trial, counted with its cycle.
  void add_food_unpicked(std::int64_t cycle_id, const FoodUnpicked& product);
  /// Picked, held, failed, rejected and missed products; cycle 0: every cycle.
  FoodCounts food_counts(std::int64_t cycle_id = 0);
  /// Failure against measured size deviation, from the food rows.
  std::vector<FoodDeviationBin> food_size_deviation(const FoodDeviationQuery& query);

  // The plant side (issue 14; plant_store.cpp): the state history OEE reads
  // and the MQTT outbox. Their tables are made when missing, whatever the
  // schema version (like the access store's), so they need no version step.
  /// Appends a state change, as the cell saw it happen.
  void record_state(const std::string& at_utc, PackmlState state);
  /// The changes in [from, to), led by the last one before `from` (the state
  /// the range begins in), oldest first.
  std::vector<plant::StateChange> state_changes(plant::UtcMs from, plant::UtcMs to);
  /// The trials that ended in [from, to), with their recipe version's rated rate.
  std::vector<plant::TrialPoint> trial_points(plant::UtcMs from, plant::UtcMs to);
  /// At most `limit` unsent outbox rows after row `after_id` (the publisher's
  /// window: those before it are in flight), in the order their trials were stored.
  std::vector<OutboxEntry> outbox_pending(int limit, std::int64_t after_id = 0);
  /// The broker acknowledged these rows' messages (PUBACK); one transaction,
  /// not fsynced (a lost mark only sends the trial again).
  void mark_outbox_sent(const std::vector<std::int64_t>& ids);
  long outbox_pending_count();
  /// A number that changes whenever another connection (the cell's writer)
  /// commits to the file, and only then (PRAGMA data_version): the publisher
  /// reads the outbox again only when it changed, not on every turn of its loop.
  std::int64_t data_version();
  /// Trials this store wrote without an outbox row because it was full.
  std::int64_t outbox_refused() const { return outbox_refused_; }

  /// Group commit, for a writer that finds several writes queued: the writes
  /// from begin_batch() to commit_batch() share one transaction (one commit,
  /// one fsync, one lock), instead of one each. Any write in it that throws
  /// leaves the whole batch to rollback_batch(); the caller then does the
  /// writes again one by one, so that each fails or succeeds on its own.
  void begin_batch();
  void commit_batch();
  void rollback_batch() noexcept;

  /// Reads from its construction to its end share one read transaction: one
  /// snapshot, and the file's locks taken once instead of once per statement
  /// (the publisher reads a window of trials, each several statements).
  class ReadTransaction {
   public:
    explicit ReadTransaction(TrialStore& store);
    ~ReadTransaction();
    ReadTransaction(const ReadTransaction&) = delete;
    ReadTransaction& operator=(const ReadTransaction&) = delete;

   private:
    TrialStore& store_;
  };

 private:
  /// The trial's running row (and a smart-cup recipe's parameters), inside
  /// the caller's transaction.
  std::int64_t insert_trial_row(std::int64_t cycle_id, std::int64_t recipe_version_id,
                                const Recipe& recipe, std::uint64_t index,
                                const std::string& started_utc);
  /// The finished trial's row, counts, traces, events and outbox row, inside
  /// the caller's transaction.
  void write_completed_trial(std::int64_t trial_id, const TrialRecord& record,
                             const Classification& verdict, const TrialAnalytics& analytics);
  void migrate();
  void ensure_plant_tables();
  /// In complete_trial's transaction: the trial's outbox row, if there is room.
  void queue_outbox(std::int64_t trial_id);
  /// Runs a write, turning SQLite's failures into IoError naming the file.
  template <typename Write>
  auto guarded(const char* what, Write&& write) -> decltype(write());
  std::string path_;
  SQLite::Database db_;
  /// The statements of db_ (statement_cache.hpp), kept after it: they are
  /// finalized before it closes.
  std::unique_ptr<StatementCache> statements_;
  std::optional<SQLite::Statement> data_version_;  ///< prepared once: it is asked often
  StoreLimits limits_;
  std::int64_t outbox_refused_ = 0;
  /// queue_outbox's upper bound of the unsent rows: counted, then raised by
  /// each row this store adds (only another connection's marks lower the
  /// true count, and they change data_version); none: count again.
  std::optional<std::int64_t> outbox_bound_;
  std::int64_t outbox_counted_at_ = -1;  ///< data_version() when it was counted
  bool batch_open_ = false;              ///< the writes join the batch's transaction
  std::int64_t outbox_refused_before_batch_ = 0;
};

}  // namespace pickcell::db

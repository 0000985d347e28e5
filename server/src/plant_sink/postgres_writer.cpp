// Batches into PostgreSQL. Idempotent by construction: a trial's key is
// (cell, trial_id, started_utc), and a replayed record carries the start it
// had, so writing a batch twice stores it once.

#include "pickcell/server/plant_sink/postgres_writer.hpp"

#include <algorithm>
#include <cstdio>
#include <map>
#include <pqxx/pqxx>
#include <tuple>

#include "pickcell/core/errors.hpp"
#include "pickcell/core/text_input.hpp"

namespace pickcell::plant {

const char* const kPlantSchemaSql = R"sql(
CREATE TABLE IF NOT EXISTS plant_trials (
  cell           text NOT NULL,  -- site/area/line/cell, from the topic
  site           text NOT NULL,
  area           text NOT NULL,
  line           text NOT NULL,
  trial_id       bigint NOT NULL, -- the cell's own trial id, from the topic
  started_utc    timestamptz NOT NULL,
  ended_utc      timestamptz,
  recipe         text NOT NULL,
  recipe_version integer,
  kind           text NOT NULL,
  strategy       text NOT NULL,
  product        text NOT NULL,
  state          text NOT NULL,
  outcome        text CHECK (outcome IN ('S', 'FL', 'FM', 'FML', 'aborted')),
  reason         text NOT NULL,
  duration_s     double precision,
  attempts       integer,
  jumps          integer,
  record         jsonb NOT NULL,
  stored_utc     timestamptz NOT NULL DEFAULT clock_timestamp(),
  PRIMARY KEY (cell, trial_id, started_utc)
) PARTITION BY RANGE (started_utc);
CREATE INDEX IF NOT EXISTS plant_trials_line_started ON plant_trials (site, area, line, started_utc);
CREATE TABLE IF NOT EXISTS plant_cell_documents (
  cell         text NOT NULL,
  kind         text NOT NULL CHECK (kind IN ('oee', 'state')),
  site         text NOT NULL,
  area         text NOT NULL,
  line         text NOT NULL,
  received_utc timestamptz NOT NULL DEFAULT clock_timestamp(),
  document     jsonb NOT NULL,
  computed_utc timestamptz,      -- an oee document's to_utc: the older never replaces the newer
  PRIMARY KEY (cell, kind)
);
ALTER TABLE plant_cell_documents ADD COLUMN IF NOT EXISTS computed_utc timestamptz;
CREATE TABLE IF NOT EXISTS plant_oee_periods (
  cell                text NOT NULL,
  site                text NOT NULL,
  area                text NOT NULL,
  line                text NOT NULL,
  group_by            text NOT NULL CHECK (group_by IN ('shift', 'day')),
  from_utc            timestamptz NOT NULL,
  to_utc              timestamptz NOT NULL,
  period              text NOT NULL,  -- the group: 2026-12-14/early, or 2026-12-14
  day                 date NOT NULL,  -- the day the shift started
  shift               text,           -- NULL by day
  planned_s           double precision NOT NULL,
  execute_s           double precision NOT NULL,
  trials              bigint NOT NULL,
  s                   bigint NOT NULL,
  fl                  bigint NOT NULL,
  fm                  bigint NOT NULL,
  fml                 bigint NOT NULL,
  picks_per_min       double precision,
  rated_picks_per_min double precision,
  availability        double precision,
  performance         double precision,
  quality             double precision,
  oee                 double precision,
  computed_utc        timestamptz NOT NULL,  -- its document's to_utc
  received_utc        timestamptz NOT NULL DEFAULT clock_timestamp(),
  PRIMARY KEY (cell, group_by, from_utc)
);
CREATE INDEX IF NOT EXISTS plant_oee_periods_line_day ON plant_oee_periods (site, area, line, day);
CREATE TABLE IF NOT EXISTS plant_dead_letters (
  id           bigserial PRIMARY KEY,
  received_utc timestamptz NOT NULL DEFAULT clock_timestamp(),
  topic        text NOT NULL,
  code         text NOT NULL,
  detail       text NOT NULL,
  payload      bytea NOT NULL  -- the first 64 KiB
);
-- The cell's 95% Wilson interval (db/src/wilson.cpp, z = 1.96) for k events
-- in n trials, so that plant queries give the bounds the console gives.
CREATE OR REPLACE FUNCTION plant_wilson_low(k bigint, n bigint) RETURNS double precision
LANGUAGE sql IMMUTABLE AS $$
  SELECT CASE WHEN n <= 0 THEN 0.0 ELSE greatest(0.0,
    (k::float8 / n + 1.959963984540054 ^ 2 / (2.0 * n)
     - 1.959963984540054 * sqrt((k::float8 / n) * (1 - k::float8 / n) / n
                                + 1.959963984540054 ^ 2 / (4.0 * n * n)))
    / (1 + 1.959963984540054 ^ 2 / n)) END $$;
CREATE OR REPLACE FUNCTION plant_wilson_high(k bigint, n bigint) RETURNS double precision
LANGUAGE sql IMMUTABLE AS $$
  SELECT CASE WHEN n <= 0 THEN 1.0 ELSE least(1.0,
    (k::float8 / n + 1.959963984540054 ^ 2 / (2.0 * n)
     + 1.959963984540054 * sqrt((k::float8 / n) * (1 - k::float8 / n) / n
                                + 1.959963984540054 ^ 2 / (4.0 * n * n)))
    / (1 + 1.959963984540054 ^ 2 / n)) END $$;
)sql";

namespace {

// Every sink runs the DDL; PostgreSQL's IF NOT EXISTS is not safe against a
// concurrent twin, so the DDL is serialised on one advisory lock.
constexpr long kDdlLock = 0x706c616e74;  // "plant"
constexpr std::size_t kDeadLetterBytes = 64 * 1024;

std::string first_line(const std::string& text) {
  std::string line = text.substr(0, text.find('\n'));
  return printable(line, 200);
}

template <typename T>
std::string sql_optional(const pqxx::transaction_base& w, const std::optional<T>& value) {
  if (!value) return "NULL";
  if constexpr (std::is_same_v<T, std::string>) {
    return w.quote(*value);
  } else if constexpr (std::is_same_v<T, double>) {
    char text[64];
    std::snprintf(text, sizeof text, "%.17g", *value);
    return text;
  } else {
    return std::to_string(*value);
  }
}

std::string trial_values(const pqxx::transaction_base& w, const TrialRow& r) {
  return "(" + w.quote(r.cell.path()) + "," + w.quote(r.cell.site) + "," + w.quote(r.cell.area) +
         "," + w.quote(r.cell.line) + "," + std::to_string(r.trial_id) + "," +
         w.quote(r.started_utc) + "," + sql_optional(w, r.ended_utc) + "," + w.quote(r.recipe) +
         "," + sql_optional(w, r.recipe_version) + "," + w.quote(r.kind) + "," +
         w.quote(r.strategy) + "," + w.quote(r.product) + "," + w.quote(r.state) + "," +
         sql_optional(w, r.outcome) + "," + w.quote(r.reason) + "," +
         sql_optional(w, r.duration_s) + "," + sql_optional(w, r.attempts) + "," +
         sql_optional(w, r.jumps) + "," + w.quote(r.record_json) + "::jsonb)";
}

constexpr const char* kTrialInsert =
    "INSERT INTO plant_trials (cell, site, area, line, trial_id, started_utc, ended_utc, recipe, "
    "recipe_version, kind, strategy, product, state, outcome, reason, duration_s, attempts, "
    "jumps, record) VALUES ";
constexpr const char* kTrialConflict = " ON CONFLICT (cell, trial_id, started_utc) DO NOTHING";

constexpr const char* kPeriodInsert =
    "INSERT INTO plant_oee_periods (cell, site, area, line, group_by, from_utc, to_utc, period, "
    "day, shift, planned_s, execute_s, trials, s, fl, fm, fml, picks_per_min, "
    "rated_picks_per_min, availability, performance, quality, oee, computed_utc) VALUES ";
// Ordered by the document's to_utc, the time the cell computed it: a period
// already written from a newer document keeps its figures.
constexpr const char* kPeriodConflict =
    " ON CONFLICT (cell, group_by, from_utc) DO UPDATE SET site = EXCLUDED.site, "
    "area = EXCLUDED.area, line = EXCLUDED.line, to_utc = EXCLUDED.to_utc, "
    "period = EXCLUDED.period, day = EXCLUDED.day, shift = EXCLUDED.shift, "
    "planned_s = EXCLUDED.planned_s, execute_s = EXCLUDED.execute_s, trials = EXCLUDED.trials, "
    "s = EXCLUDED.s, fl = EXCLUDED.fl, fm = EXCLUDED.fm, fml = EXCLUDED.fml, "
    "picks_per_min = EXCLUDED.picks_per_min, rated_picks_per_min = EXCLUDED.rated_picks_per_min, "
    "availability = EXCLUDED.availability, performance = EXCLUDED.performance, "
    "quality = EXCLUDED.quality, oee = EXCLUDED.oee, computed_utc = EXCLUDED.computed_utc, "
    "received_utc = EXCLUDED.received_utc "
    "WHERE plant_oee_periods.computed_utc < EXCLUDED.computed_utc";

std::string period_values(const pqxx::transaction_base& w, const CellDocument& d,
                          const OeePeriod& p) {
  const auto number = [&](double v) { return sql_optional(w, std::optional<double>(v)); };
  return "(" + w.quote(d.cell.path()) + "," + w.quote(d.cell.site) + "," + w.quote(d.cell.area) +
         "," + w.quote(d.cell.line) + "," + w.quote(d.oee->group_by) + "," +
         w.quote(format_utc(p.from)) + "," + w.quote(format_utc(p.to)) + "," + w.quote(p.group) +
         "," + w.quote(p.day) + "," + sql_optional(w, p.shift) + "," + number(p.planned_s) + "," +
         number(p.execute_s) + "," + std::to_string(p.trials) + "," + std::to_string(p.s) + "," +
         std::to_string(p.fl) + "," + std::to_string(p.fm) + "," + std::to_string(p.fml) + "," +
         sql_optional(w, p.picks_per_min) + "," + sql_optional(w, p.rated_picks_per_min) + "," +
         sql_optional(w, p.availability) + "," + sql_optional(w, p.performance) + "," +
         sql_optional(w, p.quality) + "," + sql_optional(w, p.oee) + "," +
         w.quote(format_utc(d.oee->to)) + ")";
}

void dead_letter(pqxx::transaction_base& w, const std::string& topic, const std::string& code,
                 const std::string& detail, const std::string& payload) {
  const std::string kept = payload.substr(0, kDeadLetterBytes);
  w.exec("INSERT INTO plant_dead_letters (topic, code, detail, payload) VALUES (" +
         w.quote(printable(topic, 512)) + "," + w.quote(code) + "," +
         w.quote(printable(detail, 512)) + "," +
         w.quote_raw(reinterpret_cast<const unsigned char*>(kept.data()), kept.size()) + ")");
}

// The next month's first day, for a partition's upper bound.
std::string next_month(const std::string& month) {
  int year = std::stoi(month.substr(0, 4)), m = std::stoi(month.substr(5, 2));
  if (++m == 13) {
    m = 1;
    ++year;
  }
  char text[32];
  std::snprintf(text, sizeof text, "%04d-%02d", year, m);
  return text;
}

}  // namespace

PostgresWriter::PostgresWriter(std::string conninfo) : conninfo_(std::move(conninfo)) {}
PostgresWriter::~PostgresWriter() = default;

bool PostgresWriter::connected() const { return connection_ && connection_->is_open(); }

void PostgresWriter::drop_connection() {
  connection_.reset();
  months_.clear();
}

void PostgresWriter::connect() {
  if (connected()) return;
  drop_connection();
  try {
    auto c = std::make_unique<pqxx::connection>(conninfo_);
    try {
      // Records over 2 KB are compressed as they are stored; pglz took more
      // of the database's CPU than parsing them. A server built without lz4
      // refuses the setting and keeps pglz.
      pqxx::nontransaction session(*c);
      session.exec("SET default_toast_compression = 'lz4'");
    } catch (const pqxx::sql_error&) {
    }
    pqxx::work w(*c);
    w.exec("SELECT pg_advisory_xact_lock(" + std::to_string(kDdlLock) + ")");
    w.exec(kPlantSchemaSql);
    w.commit();
    connection_ = std::move(c);
  } catch (const pqxx::broken_connection& e) {
    throw IoError("database unreachable: " + first_line(e.what()));
  } catch (const pqxx::sql_error& e) {
    throw IoError("database refused the schema (SQLSTATE " + e.sqlstate() +
                  "): " + first_line(e.what()));
  } catch (const std::exception& e) {
    throw IoError("database error: " + first_line(e.what()));
  }
}

void PostgresWriter::ensure_partitions(const std::vector<ReceivedMessage>& batch) {
  std::set<std::string> wanted;
  for (const auto& m : batch)
    if (const auto* t = std::get_if<TrialRow>(&m.parsed)) {
      const std::string month = start_month(t->started_utc);
      if (!months_.count(month)) wanted.insert(month);
    }
  if (wanted.empty()) return;
  pqxx::work w(*connection_);
  w.exec("SELECT pg_advisory_xact_lock(" + std::to_string(kDdlLock) + ")");
  for (const std::string& month : wanted) {
    std::string name = "plant_trials_" + month;
    name[name.size() - 3] = '_';  // plant_trials_2026_12
    w.exec("CREATE TABLE IF NOT EXISTS " + name + " PARTITION OF plant_trials FOR VALUES FROM (" +
           w.quote(month + "-01T00:00:00Z") + ") TO (" +
           w.quote(next_month(month) + "-01T00:00:00Z") + ")");
  }
  w.commit();
  months_.insert(wanted.begin(), wanted.end());
}

BatchResult PostgresWriter::write(const std::vector<ReceivedMessage>& batch) {
  connect();
  BatchResult result;
  try {
    ensure_partitions(batch);
    std::vector<const TrialRow*> trials;
    // Upserting one key twice in a statement is an error: one document per
    // cell and kind (of oee the newest, by to_utc; else the last), and one
    // period per key, from the newest document that has it. Every oee
    // document gives its periods: a batch may span midnight (a backlog).
    std::map<std::pair<std::string, std::string>, const ReceivedMessage*> documents;
    std::map<std::tuple<std::string, std::string, UtcMs>,
             std::pair<const CellDocument*, const OeePeriod*>>
        periods;
    std::vector<const ReceivedMessage*> document_messages, partial, bad;
    auto newer = [](const CellDocument& a, const CellDocument& than) {
      return !a.oee || !than.oee || a.oee->to >= than.oee->to;
    };
    for (const auto& m : batch) {
      if (const auto* t = std::get_if<TrialRow>(&m.parsed)) {
        trials.push_back(t);
      } else if (const auto* d = std::get_if<CellDocument>(&m.parsed)) {
        document_messages.push_back(&m);
        const ReceivedMessage*& held = documents[{d->cell.path(), d->topic_kind}];
        if (held == nullptr || newer(*d, std::get<CellDocument>(held->parsed))) held = &m;
        if (!d->oee) continue;
        if (!d->oee->skipped.empty()) partial.push_back(&m);
        for (const OeePeriod& p : d->oee->periods) {
          auto& kept = periods[{d->cell.path(), d->oee->group_by, p.from}];
          if (kept.first == nullptr || newer(*d, *kept.first)) kept = {d, &p};
        }
      } else {
        bad.push_back(&m);
      }
    }
    // The documents and their periods (one statement each) in the batch's
    // transaction: the stored document and the history commit together.
    auto write_documents = [&](pqxx::transaction_base& w) {
      if (documents.empty()) return;
      std::string sql =
          "INSERT INTO plant_cell_documents (cell, kind, site, area, line, document, "
          "computed_utc) VALUES ";
      bool first = true;
      for (const auto& [key, m] : documents) {
        const auto& d = std::get<CellDocument>(m->parsed);
        sql += (first ? "(" : ",(") + w.quote(key.first) + "," + w.quote(key.second) + "," +
               w.quote(d.cell.site) + "," + w.quote(d.cell.area) + "," + w.quote(d.cell.line) +
               "," + w.quote(d.document_json) + "::jsonb," +
               (d.oee ? w.quote(format_utc(d.oee->to)) + "::timestamptz" : "NULL") + ")";
        first = false;
      }
      // A replayed or late oee document (a retained one redelivered at a
      // reconnect, two sinks out of order) never replaces a newer one.
      sql +=
          " ON CONFLICT (cell, kind) DO UPDATE SET document = EXCLUDED.document, "
          "received_utc = EXCLUDED.received_utc, site = EXCLUDED.site, area = EXCLUDED.area, "
          "line = EXCLUDED.line, computed_utc = EXCLUDED.computed_utc "
          "WHERE plant_cell_documents.computed_utc IS NULL OR EXCLUDED.computed_utc IS NULL "
          "OR plant_cell_documents.computed_utc <= EXCLUDED.computed_utc";
      w.exec(sql);
      result.documents = static_cast<long>(documents.size());
      if (periods.empty()) return;
      sql = kPeriodInsert;
      first = true;
      for (const auto& [key, kept] : periods) {
        sql += (first ? "" : ",") + period_values(w, *kept.first, *kept.second);
        first = false;
      }
      sql += kPeriodConflict;
      w.exec(sql);
    };
    auto write_bad = [&](pqxx::transaction_base& w) {
      for (const ReceivedMessage* m : bad) {
        const auto& b = std::get<BadMessage>(m->parsed);
        dead_letter(w, m->topic, b.code, b.detail, m->payload);
      }
      result.dead_letters += static_cast<long>(bad.size());
    };
    // An oee document stored without some of its groups: the groups left
    // out are a dead letter of their own, with the whole document.
    auto write_partial = [&](pqxx::transaction_base& w) {
      for (const ReceivedMessage* m : partial) {
        const auto& skipped = std::get<CellDocument>(m->parsed).oee->skipped;
        dead_letter(w, m->topic, "field",
                    "the oee document is stored without " + std::to_string(skipped.size()) +
                        " malformed group(s); the first, " + skipped.front(),
                    m->payload);
      }
      result.dead_letters += static_cast<long>(partial.size());
    };
    try {
      pqxx::work w(*connection_);
      if (!trials.empty()) {
        std::string sql = kTrialInsert;
        for (std::size_t i = 0; i < trials.size(); ++i)
          sql += (i ? "," : "") + trial_values(w, *trials[i]);
        sql += kTrialConflict;
        sql += " RETURNING 1";
        result.inserted = static_cast<long>(w.exec(sql).size());
      }
      write_documents(w);
      write_partial(w);
      write_bad(w);
      w.commit();
      result.duplicates = static_cast<long>(trials.size()) - result.inserted;
      result.committed_trials = trials;
      return result;
    } catch (const pqxx::broken_connection&) {
      throw;
    } catch (const pqxx::in_doubt_error&) {
      throw;
    } catch (const pqxx::sql_error&) {
      // Some row was refused (the whole statement with it): each row alone,
      // in a savepoint, so only the refused ones become dead letters.
    }
    result = BatchResult{};
    pqxx::work w(*connection_);
    for (const TrialRow* t : trials) {
      try {
        pqxx::subtransaction one(w);
        const auto r = one.exec(std::string(kTrialInsert) + trial_values(one, *t) + kTrialConflict +
                                " RETURNING 1");
        one.commit();
        (r.size() ? result.inserted : result.duplicates) += 1;
        result.committed_trials.push_back(t);
      } catch (const pqxx::broken_connection&) {
        throw;
      } catch (const pqxx::sql_error& e) {
        const auto it = std::find_if(batch.begin(), batch.end(), [t](const ReceivedMessage& m) {
          return std::get_if<TrialRow>(&m.parsed) == t;
        });
        dead_letter(w, it->topic, "database", "refused, SQLSTATE " + e.sqlstate(), it->payload);
        ++result.dead_letters;
      }
    }
    bool documents_stored = true;
    try {
      pqxx::subtransaction docs(w);
      write_documents(docs);
      docs.commit();
    } catch (const pqxx::broken_connection&) {
      throw;
    } catch (const pqxx::sql_error& e) {
      documents_stored = false;
      result.documents = 0;
      for (const ReceivedMessage* m : document_messages)
        dead_letter(w, m->topic, "database", "refused, SQLSTATE " + e.sqlstate(), m->payload);
      result.dead_letters += static_cast<long>(document_messages.size());
    }
    if (documents_stored) write_partial(w);
    write_bad(w);
    w.commit();
    return result;
  } catch (const pqxx::broken_connection& e) {
    drop_connection();
    throw IoError("database connection lost: " + first_line(e.what()));
  } catch (const pqxx::in_doubt_error& e) {
    drop_connection();
    throw IoError("database connection lost during commit: " + first_line(e.what()));
  } catch (const pqxx::failure& e) {
    drop_connection();
    throw IoError("database error: " + first_line(e.what()));
  }
}

}  // namespace pickcell::plant

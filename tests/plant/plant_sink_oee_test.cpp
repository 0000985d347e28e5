// The plant's OEE history (plant_oee_periods) against a real PostgreSQL 15:
// the cells' oee documents, made as the publisher makes them (oee_rows and
// oee_json over a UTC day so far), written by the sink's PostgresWriter; a
// late or replayed document overwrites nothing; a malformed group is left
// out and dead-lettered; db/PLANT.md's per-line query adds the pieces up.

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <pqxx/pqxx>
#include <sstream>

#include "pickcell/core/errors.hpp"
#include "pickcell/core/plant/oee.hpp"
#include "pickcell/server/plant/oee_report.hpp"
#include "pickcell/server/plant_sink/oee_document.hpp"
#include "pickcell/server/plant_sink/postgres_writer.hpp"
#include "postgres_server.hpp"

namespace pickcell {
namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;
using plant::UtcMs;

constexpr UtcMs kHour = 3'600'000;
constexpr UtcMs kMinute = 60'000;

// Two days before today (UTC): the days stay inside "the last 7 days" of
// the query however long the test takes.
const UtcMs kDay1 = plant::day_start(server::utc_now_ms()) - 2 * plant::kMsPerDay;
const UtcMs kDay2 = kDay1 + plant::kMsPerDay;

std::vector<plant::Shift> shifts() {
  return {{"early", 6 * 60, 14 * 60}, {"night", 22 * 60, 6 * 60}};  // night: past midnight
}

/// What one cell did: its time in Execute and its trials.
struct CellHistory {
  std::vector<plant::StateSpan> execute;
  std::vector<plant::TrialPoint> trials;
  /// `n` trials from `at`, `every` apart; every tenth (i % 10 == 9) is `failure`.
  void add_trials(UtcMs at, int n, UtcMs every, TrialOutcome failure, double rated) {
    for (int i = 0; i < n; ++i)
      trials.push_back({at + i * every, i % 10 == 9 ? failure : TrialOutcome::kS, rated});
  }
};

/// The document a cell publishes at `at`: its UTC day from 00:00 to `at`
/// (server/src/plant/mqtt_publisher.cpp, the `oee` topic).
json oee_document(const CellHistory& h, UtcMs at, const std::string& cell) {
  const UtcMs from = plant::day_start(at);
  json doc = server::oee_json(
      plant::oee_rows(from, at, plant::OeeGrouping::kShift, shifts(), h.execute, h.trials), "shift",
      from, at, shifts());
  doc["cell"] = cell;
  return doc;
}

/// Cell a: Execute 06:00-12:00 of day 1, 22:00 of day 1 to 02:00 of day 2,
/// and 06:00-14:00 of day 2; 100 trials in day 1's early shift (10 FL), 40
/// in its night (20 before midnight and 20 after, 2 FM in each), rated 1
/// pick/min (a rated minute each).
CellHistory cell_a() {
  CellHistory h;
  h.execute = {{PackmlState::kExecute, kDay1 + 6 * kHour, kDay1 + 12 * kHour},
               {PackmlState::kExecute, kDay1 + 22 * kHour, kDay2 + 2 * kHour},
               {PackmlState::kExecute, kDay2 + 6 * kHour, kDay2 + 14 * kHour}};
  h.add_trials(kDay1 + 6 * kHour, 100, 3 * kMinute, TrialOutcome::kFL, 1.0);
  h.add_trials(kDay1 + 22 * kHour, 20, 5 * kMinute, TrialOutcome::kFM, 1.0);
  h.add_trials(kDay2, 20, 5 * kMinute, TrialOutcome::kFM, 1.0);
  return h;
}

/// Cell b: Execute 06:00-14:00 of day 1 and 06:00-10:00 of day 2; 200 trials
/// in day 1's early shift (20 FML) and 50 in day 2's (all S), rated 2
/// picks/min (30 rated seconds each).
CellHistory cell_b() {
  CellHistory h;
  h.execute = {{PackmlState::kExecute, kDay1 + 6 * kHour, kDay1 + 14 * kHour},
               {PackmlState::kExecute, kDay2 + 6 * kHour, kDay2 + 10 * kHour}};
  h.add_trials(kDay1 + 6 * kHour, 200, 2 * kMinute, TrialOutcome::kFML, 2.0);
  h.add_trials(kDay2 + 6 * kHour, 50, 4 * kMinute, TrialOutcome::kS, 2.0);
  return h;
}

std::string read_plant_md() {
  std::ifstream doc(std::string(PICKCELL_SOURCE_DIR) + "/db/PLANT.md");
  std::stringstream text;
  text << doc.rdbuf();
  return text.str();
}

/// The first ```sql block after `heading` in db/PLANT.md.
std::string plant_md_query(const std::string& heading) {
  const std::string md = read_plant_md();
  const auto at = md.find(heading);
  if (at == std::string::npos) return "";
  const auto sql = md.find("```sql\n", at);
  if (sql == std::string::npos) return "";
  return md.substr(sql + 7, md.find("```", sql + 7) - sql - 7);
}

class PlantOeeHistory : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    postgres_ = new test::PostgresServer(fs::temp_directory_path() /
                                         ("pickcell-plant-oee-pg-" + std::to_string(getpid())));
  }
  static void TearDownTestSuite() {
    delete postgres_;
    postgres_ = nullptr;
  }
  void SetUp() override {
    database_ = "oee" + std::to_string(++databases_);
    pqxx::connection admin(postgres_->conninfo());
    pqxx::nontransaction(admin).exec("CREATE DATABASE " + database_);
    writer_ = std::make_unique<plant::PostgresWriter>(postgres_->conninfo(database_));
  }

  /// Writes the documents in one batch, in this order.
  plant::BatchResult write(const std::vector<std::pair<std::string, json>>& documents) {
    std::vector<plant::ReceivedMessage> batch;
    for (const auto& [cell, doc] : documents) {
      const std::string topic = "pickcell/" + cell + "/oee";
      const std::string payload = doc.dump();
      batch.push_back({topic, payload, plant::parse_plant_message(topic, payload), {}});
    }
    return writer_->write(batch);
  }
  pqxx::result query(const std::string& sql) const {
    pqxx::connection c(postgres_->conninfo(database_));
    pqxx::nontransaction w(c);
    return w.exec(sql);
  }
  long query_long(const std::string& sql) const { return query(sql)[0][0].as<long>(); }

  static test::PostgresServer* postgres_;
  static inline int databases_ = 0;
  std::string database_;
  std::unique_ptr<plant::PostgresWriter> writer_;
};
test::PostgresServer* PlantOeeHistory::postgres_ = nullptr;

const std::string kCellA = "s/a/l/a", kCellB = "s/a/l/b";

UtcMs at(UtcMs day, int hour, int minute = 0) { return day + hour * kHour + minute * kMinute; }

TEST_F(PlantOeeHistory, TwoDaysOfDocumentsGiveTwoDaysOfPeriodsAndTheLineQueryAddsThemUp) {
  const CellHistory a = cell_a(), b = cell_b();
  // Day 1 at noon; then each cell's last document of day 1 (23:59) and of
  // day 2 in one batch (a backlog across midnight), a's newer one first.
  write({{kCellA, oee_document(a, at(kDay1, 12), kCellA)},
         {kCellB, oee_document(b, at(kDay1, 12), kCellB)}});
  write({{kCellA, oee_document(a, at(kDay2, 23, 59), kCellA)},
         {kCellA, oee_document(a, at(kDay1, 23, 59), kCellA)},
         {kCellB, oee_document(b, at(kDay1, 23, 59), kCellB)},
         {kCellB, oee_document(b, at(kDay2, 23, 59), kCellB)}});

  // Each cell: day 0's night from 00:00 of day 1, day 1's early and night
  // (to 23:59), day 1's night again from 00:00 of day 2, day 2's early and
  // night: six periods, starting on two days.
  EXPECT_EQ(query_long("SELECT count(*) FROM plant_oee_periods WHERE cell = 's/a/l/a'"), 6);
  EXPECT_EQ(query_long("SELECT count(*) FROM plant_oee_periods"), 12);
  EXPECT_EQ(query_long("SELECT count(DISTINCT (from_utc AT TIME ZONE 'UTC')::date) "
                       "FROM plant_oee_periods"),
            2);
  // The night shift across midnight: two periods of one group, one in each
  // day's document.
  const auto night = query(
      "SELECT to_char(from_utc AT TIME ZONE 'UTC', 'HH24:MI'), "
      "to_char(to_utc AT TIME ZONE 'UTC', 'HH24:MI'), planned_s, execute_s, trials, fm "
      "FROM plant_oee_periods WHERE cell = 's/a/l/a' AND period = '" +
      plant::utc_day(kDay1) + "/night' ORDER BY from_utc");
  ASSERT_EQ(night.size(), 2u);
  EXPECT_EQ(night[0][0].as<std::string>(), "22:00");
  EXPECT_EQ(night[0][1].as<std::string>(), "23:59");
  EXPECT_EQ(night[0][2].as<double>(), 7140.0);
  EXPECT_EQ(night[0][3].as<double>(), 7140.0);
  EXPECT_EQ(night[0][4].as<long>(), 20);
  EXPECT_EQ(night[0][5].as<long>(), 2);
  EXPECT_EQ(night[1][0].as<std::string>(), "00:00");
  EXPECT_EQ(night[1][1].as<std::string>(), "06:00");
  EXPECT_EQ(night[1][2].as<double>(), 21600.0);
  EXPECT_EQ(night[1][3].as<double>(), 7200.0);
  // The stored document is each cell's newest, whatever the batch's order.
  EXPECT_EQ(
      query("SELECT document->>'to_utc' FROM plant_cell_documents WHERE cell = 's/a/l/a'")[0][0]
          .as<std::string>(),
      plant::format_utc(at(kDay2, 23, 59)));

  // db/PLANT.md's query, per line and shift, against sums made by hand from
  // the spans and trials above.
  const std::string sql = plant_md_query("### OEE per line and shift, from the history");
  ASSERT_FALSE(sql.empty());
  const auto rows = query(sql);
  struct Expected {
    UtcMs day;
    std::string shift;
    long cells;
    std::optional<double> availability, performance, quality;
  };
  const std::vector<Expected> expected = {
      // Day 0's night from 00:00 to 06:00 of day 1, both cells idle.
      {kDay1 - plant::kMsPerDay, "night", 2, 0.0, std::nullopt, std::nullopt},
      // a: 6 h of 8 in Execute, 100 rated minutes; b: 8 h of 8, 200 x 30 s.
      {kDay1, "early", 2, (6.0 + 8.0) / 16.0, (6000.0 + 6000.0) / (21600.0 + 28800.0),
       (90.0 + 180.0) / 300.0},
      // 22:00-23:59 and 00:00-06:00 (the minute 23:59-24:00 is in no
      // document); a in Execute 7140 s and 7200 s, b not at all.
      {kDay1, "night", 2, (7140.0 + 7200.0) / (2 * (7140.0 + 21600.0)),
       40 * 60.0 / (7140.0 + 7200.0), 36.0 / 40.0},
      // a: 8 h in Execute and no trial (performance 0); b: 4 h, 50 x 30 s.
      {kDay2, "early", 2, (8.0 + 4.0) / 16.0, (0.0 + 50 * 30.0) / (28800.0 + 14400.0), 1.0},
      {kDay2, "night", 2, 0.0, std::nullopt, std::nullopt},
  };
  ASSERT_EQ(rows.size(), expected.size()) << sql;
  auto near = [](const pqxx::field& f, std::optional<double> want, const std::string& what) {
    if (!want) {
      EXPECT_TRUE(f.is_null()) << what << " = " << f.c_str();
      return;
    }
    ASSERT_FALSE(f.is_null()) << what;
    EXPECT_NEAR(f.as<double>(), *want, 1e-12) << what;
  };
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const Expected& e = expected[i];
    const std::string what = plant::utc_day(e.day) + "/" + e.shift;
    EXPECT_EQ(rows[i]["line"].as<std::string>(), "l");
    EXPECT_EQ(rows[i]["day"].as<std::string>(), plant::utc_day(e.day)) << what;
    EXPECT_EQ(rows[i]["shift"].as<std::string>(), e.shift) << what;
    EXPECT_EQ(rows[i]["cells"].as<long>(), e.cells) << what;
    near(rows[i]["availability"], e.availability, what + " availability");
    near(rows[i]["performance"], e.performance, what + " performance");
    near(rows[i]["quality"], e.quality, what + " quality");
  }
}

TEST_F(PlantOeeHistory, AReplayedOrLateDocumentOverwritesNothingNewer) {
  const CellHistory a = cell_a();
  const json newest = oee_document(a, at(kDay2, 23, 59), kCellA);
  write({{kCellA, newest}});
  const std::string figures =
      "SELECT string_agg(concat_ws(',', from_utc, to_utc, planned_s, execute_s, trials, "
      "performance, computed_utc), ';' ORDER BY from_utc) FROM plant_oee_periods";
  const std::string before = query(figures)[0][0].as<std::string>();
  // The same cell's noon document of day 2 arrives late (another sink, a
  // backlog): it changes nothing, neither the periods nor the document.
  const auto late = write({{kCellA, oee_document(a, at(kDay2, 12), kCellA)}});
  EXPECT_EQ(late.dead_letters, 0);
  EXPECT_EQ(query(figures)[0][0].as<std::string>(), before);
  EXPECT_EQ(query_long("SELECT count(*) FROM plant_oee_periods"), 3);
  EXPECT_EQ(query("SELECT to_char(to_utc AT TIME ZONE 'UTC', 'HH24:MI') FROM plant_oee_periods "
                  "WHERE period = '" +
                  plant::utc_day(kDay2) + "/early'")[0][0]
                .as<std::string>(),
            "14:00");
  EXPECT_EQ(query("SELECT document::text FROM plant_cell_documents")[0][0].as<std::string>(),
            query("SELECT '" + newest.dump() + "'::jsonb::text")[0][0].as<std::string>());
  // The newest again (the retained one at a reconnect): its periods are not
  // even rewritten.
  const std::string received = "SELECT string_agg(received_utc::text, ';') FROM plant_oee_periods";
  const std::string received_before = query(received)[0][0].as<std::string>();
  write({{kCellA, newest}});
  EXPECT_EQ(query(figures)[0][0].as<std::string>(), before);
  EXPECT_EQ(query(received)[0][0].as<std::string>(), received_before);
  // A newer one does replace them: day 2 was not over at 23:59.
  write({{kCellA, oee_document(a, at(kDay2, 23, 59) + 30'000, kCellA)}});
  EXPECT_NE(query(figures)[0][0].as<std::string>(), before);
  EXPECT_EQ(query_long("SELECT count(*) FROM plant_oee_periods WHERE computed_utc = '" +
                       plant::format_utc(at(kDay2, 23, 59) + 30'000) + "'"),
            3);
}

TEST_F(PlantOeeHistory, AMalformedGroupIsLeftOutAndDeadLetteredAndTheRestStored) {
  json doc = oee_document(cell_a(), at(kDay1, 23, 59), kCellA);
  ASSERT_EQ(doc["groups"].size(), 3u);
  doc["groups"][1]["execute_s"] = 1e9;  // more than planned
  write({{kCellA, doc}});
  EXPECT_EQ(query_long("SELECT count(*) FROM plant_oee_periods"), 2);
  EXPECT_EQ(query_long("SELECT count(*) FROM plant_oee_periods WHERE period = '" +
                       plant::utc_day(kDay1) + "/early'"),
            0);
  EXPECT_EQ(query_long("SELECT count(*) FROM plant_cell_documents"), 1);
  const auto letter = query(
      "SELECT code, detail, topic, convert_from(payload, 'UTF8') FROM "
      "plant_dead_letters");
  ASSERT_EQ(letter.size(), 1u);
  EXPECT_EQ(letter[0][0].as<std::string>(), "field");
  EXPECT_EQ(letter[0][1].as<std::string>(),
            "the oee document is stored without 1 malformed group(s); the first, groups/1: "
            "execute_s is more than planned_s");
  EXPECT_EQ(letter[0][2].as<std::string>(), "pickcell/s/a/l/a/oee");
  EXPECT_EQ(letter[0][3].as<std::string>(), doc.dump());
  // A document without its time is no oee document: a dead letter, and the
  // stored one stays.
  json timeless = doc;
  timeless.erase("to_utc");
  const auto r = write({{kCellA, timeless}});
  EXPECT_EQ(r.documents, 0);
  EXPECT_EQ(r.dead_letters, 1);
  EXPECT_EQ(query("SELECT detail FROM plant_dead_letters ORDER BY id DESC LIMIT 1")[0][0]
                .as<std::string>(),
            "the oee document: to_utc is missing");
  EXPECT_EQ(query("SELECT document->>'to_utc' FROM plant_cell_documents")[0][0].as<std::string>(),
            plant::format_utc(at(kDay1, 23, 59)));
}

// The checks alone: a real document passes whole; each field a group's
// figures depend on, broken, leaves that group out and says why.
TEST(PlantOeeDocument, APublishersDocumentPassesAndEachBrokenFieldIsNamed) {
  const json doc = oee_document(cell_a(), at(kDay1, 23, 59), kCellA);
  const plant::OeeDocument ok = plant::parse_oee_document(doc);
  EXPECT_EQ(ok.group_by, "shift");
  EXPECT_EQ(ok.to, at(kDay1, 23, 59));
  ASSERT_EQ(ok.periods.size(), 3u);
  EXPECT_TRUE(ok.skipped.empty());
  EXPECT_EQ(ok.periods[1].group, plant::utc_day(kDay1) + "/early");
  EXPECT_EQ(ok.periods[1].trials, 100);
  EXPECT_EQ(ok.periods[1].fl, 10);
  struct Case {
    const char* key;
    json value;
    std::string says;
  };
  const std::vector<Case> cases = {
      {"planned_s", -1, "planned_s must be a non-negative number"},
      {"planned_s", 1e9, "planned_s is longer than from_utc to to_utc"},
      {"execute_s", "8h", "execute_s must be a non-negative number"},
      {"trials", 99, "s + fl + fm + fml is not trials"},
      {"s", 1.5, "s must be an integer"},
      {"fl", nullptr, "fl must be an integer"},
      {"availability", 1.5, "availability must be null or a number from 0 to 1"},
      {"performance", -0.1, "performance must be null or a non-negative number"},
      {"from_utc", "2026-13-01T00:00:00Z", "from_utc is not a UTC time"},
      {"to_utc", plant::format_utc(at(kDay2, 1)), "outside the document's range"},
      {"day", "2026-1-1", "day is not a date"},
      {"shift", nullptr, "shift is not a shift's name"},
      {"group", "another", "group is not day/shift"},
      {"from_utc", doc["groups"][0]["from_utc"], "from_utc is another group's from_utc"},
  };
  for (const Case& c : cases) {
    json broken = doc;
    broken["groups"][1][c.key] = c.value;
    const plant::OeeDocument d = plant::parse_oee_document(broken);
    EXPECT_EQ(d.periods.size(), 2u) << c.key;
    ASSERT_EQ(d.skipped.size(), 1u) << c.key;
    EXPECT_EQ(d.skipped[0].rfind("groups/1: ", 0), 0u) << d.skipped[0];
    EXPECT_NE(d.skipped[0].find(c.says), std::string::npos) << d.skipped[0];
  }
  json missing = doc;
  missing["groups"][2].erase("execute_s");
  EXPECT_EQ(plant::parse_oee_document(missing).skipped.at(0), "groups/2: execute_s is missing");
  // The document itself: what orders it and holds its periods.
  for (const auto& [key, value] :
       std::vector<std::pair<std::string, json>>{{"group_by", "week"},
                                                 {"to_utc", "yesterday"},
                                                 {"to_utc", "1999-12-31T23:00:00Z"},
                                                 {"from_utc", plant::format_utc(at(kDay2, 0))},
                                                 {"groups", json::object()}}) {
    json broken = doc;
    broken[key] = value;
    EXPECT_THROW(plant::parse_oee_document(broken), InvalidInput) << key << " " << value;
  }
  EXPECT_THROW(plant::parse_oee_document(json::array()), InvalidInput);
}

}  // namespace
}  // namespace pickcell

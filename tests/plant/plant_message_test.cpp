// What the sink makes of a topic and a payload, without a broker or a database.

#include "pickcell/server/plant_sink/plant_message.hpp"

#include <gtest/gtest.h>

#include "pickcell/core/errors.hpp"
#include "pickcell/server/plant_sink/sink_options.hpp"
#include "trial_publisher.hpp"

namespace pickcell::plant {
namespace {

TEST(PlantMessage, CellAndTrialIdComeFromTheTopicNotThePayload) {
  auto record = test::trial_record(7);
  record["cell"] = "other/x/y/z";
  record["trial_id"] = 999;
  const PlantMessage m =
      parse_plant_message("pickcell/site/area/line-2/cell_7/trial/42", record.dump());
  const auto* row = std::get_if<TrialRow>(&m);
  ASSERT_NE(row, nullptr);
  EXPECT_EQ(row->cell.path(), "site/area/line-2/cell_7");
  EXPECT_EQ(row->cell.line, "line-2");
  EXPECT_EQ(row->trial_id, 42);
  EXPECT_EQ(row->outcome, record["outcome"].get<std::string>());
  EXPECT_EQ(row->recipe_version, record["recipe_version"].get<int>());
  EXPECT_EQ(start_month(row->started_utc), "2026-12");
}

TEST(PlantMessage, BadTopicsAndPayloadsSayWhy) {
  const std::string good = test::trial_record(1).dump();
  const std::vector<std::pair<std::string, std::string>> topics = {
      {"pickcell/s/a/l/trial/1", "topic"},
      {"other/s/a/l/c/trial/1", "topic"},
      {"pickcell/s/a/l/c/trial/0", "topic"},
      {"pickcell/s/a/l/c/trial/-1", "topic"},
      {"pickcell/s/a/l/c/trial/1/x", "topic"},
      {"pickcell/s/+/l/c/trial/1", "topic"},
      {"pickcell/s/a/l/c/trial/99999999999999999999", "topic"}};
  for (const auto& [topic, code] : topics) {
    const PlantMessage m = parse_plant_message(topic, good);
    ASSERT_TRUE(std::holds_alternative<BadMessage>(m)) << topic;
    EXPECT_EQ(std::get<BadMessage>(m).code, code) << topic;
  }
  auto with = [](const char* key, nlohmann::json value) {
    auto r = test::trial_record(1);
    r[key] = value;
    return r.dump();
  };
  const std::vector<std::pair<std::string, std::string>> payloads = {
      {"", "json"},
      {"[1,2]", "field"},
      {with("started_utc", "yesterday"), "field"},
      {with("started_utc", "1970-01-01T00:00:00Z"), "field"},
      {with("outcome", "maybe"), "field"},
      {with("duration_s", -1), "field"},
      {with("recipe", nullptr), "field"},
      {with("attempts", 1.5), "field"},
      {with("reason", std::string("x\0y", 3)), "json"},
      {std::string(2 * 1024 * 1024, ' '), "json"},
      {std::string(100, '[') + std::string(100, ']'), "json"}};
  for (const auto& [payload, code] : payloads) {
    const PlantMessage m = parse_plant_message("pickcell/s/a/l/c/trial/1", payload);
    ASSERT_TRUE(std::holds_alternative<BadMessage>(m)) << payload.substr(0, 80);
    EXPECT_EQ(std::get<BadMessage>(m).code, code) << payload.substr(0, 80);
  }
}

TEST(PlantMessage, TrialTimesAreTheStoresUtcFormat) {
  auto started = [](const std::string& utc) {
    auto r = test::trial_record(1);
    r["started_utc"] = utc;
    return std::holds_alternative<TrialRow>(
        parse_plant_message("pickcell/s/a/l/c/trial/1", r.dump()));
  };
  for (const char* good : {"2026-12-17T10:00Z", "2026-12-17T10:00:59Z", "2026-12-17T23:59:00.5Z",
                           "2099-01-31T00:00:00.123456Z", "2000-10-01T09:05:07.000Z"})
    EXPECT_TRUE(started(good)) << good;
  for (const char* bad :
       {"2026-12-17T10:00", "2026-12-17 10:00:00Z", "2026-13-01T10:00Z", "2026-00-01T10:00Z",
        "2026-12-00T10:00Z", "2026-12-32T10:00Z", "2026-12-17T24:00Z", "2026-12-17T10:60Z",
        "2026-12-17T10:00:60Z", "2026-12-17T10:00:00.Z", "2026-12-17T10:00:00.1234567Z",
        "2026-12-17T10:00.5Z", "2126-12-17T10:00Z", "1999-12-17T10:00Z", "2026-1-17T10:00Z",
        "2026-12-17T10:00ZZ", "2026-12-17T1a:00Z", ""})
    EXPECT_FALSE(started(bad)) << bad;
}

TEST(PlantMessage, CellLevelsAndTrialIdsAreCheckedByCharacter) {
  const std::string good = test::trial_record(1).dump();
  auto kept = [&](const std::string& topic) {
    return std::holds_alternative<TrialRow>(parse_plant_message(topic, good));
  };
  EXPECT_TRUE(kept("pickcell/site.1/area_2/line-3/" + std::string(64, 'c') + "/trial/1"));
  EXPECT_TRUE(kept("pickcell/s/a/l/c/trial/999999999999999999"));  // 18 digits
  EXPECT_FALSE(kept("pickcell/s/a/l/" + std::string(65, 'c') + "/trial/1"));
  EXPECT_FALSE(kept("pickcell/s/a/l//trial/1"));
  EXPECT_FALSE(kept("pickcell/s/a/l/c d/trial/1"));
  EXPECT_FALSE(kept("pickcell/s/a/l/c/trial/01"));
  EXPECT_FALSE(kept("pickcell/s/a/l/c/trial/1000000000000000000"));  // 19 digits
  EXPECT_FALSE(kept("pickcell/s/a/l/c/trial/1e3"));
}

TEST(PlantMessage, OeeAndStateAreKeptAsDocuments) {
  const PlantMessage oee =
      parse_plant_message("pickcell/s/a/l/c/oee",
                          R"({"group_by": "day", "from_utc": "2026-12-16T00:00:00.000Z",)"
                          R"( "to_utc": "2026-12-16T10:00:00.000Z", "groups": [], "oee": 0.61})");
  ASSERT_TRUE(std::holds_alternative<CellDocument>(oee));
  EXPECT_EQ(std::get<CellDocument>(oee).topic_kind, "oee");
  ASSERT_TRUE(std::get<CellDocument>(oee).oee.has_value());
  EXPECT_EQ(std::get<CellDocument>(oee).oee->group_by, "day");
  // Without its times an oee document cannot be ordered: a bad field.
  const PlantMessage timeless = parse_plant_message("pickcell/s/a/l/c/oee", R"({"oee": 0.61})");
  ASSERT_TRUE(std::holds_alternative<BadMessage>(timeless));
  EXPECT_EQ(std::get<BadMessage>(timeless).code, "field");
  const PlantMessage state = parse_plant_message("pickcell/s/a/l/c/state", "offline");
  ASSERT_TRUE(std::holds_alternative<CellDocument>(state));
  EXPECT_EQ(std::get<CellDocument>(state).document_json, "\"offline\"");
  EXPECT_TRUE(std::holds_alternative<BadMessage>(parse_plant_message("pickcell/s/a/l/c/oee", "{")));
}

TEST(SinkOptions, DefaultClientIdIsStableAndNamesTheGroup) {
  SinkOptions a, b;
  a.mqtt_uri = b.mqtt_uri = "tcp://broker:1883";
  a.postgres = b.postgres = "host=db dbname=plant";
  validate_sink_options(a);
  validate_sink_options(b);
  EXPECT_EQ(a.client_id, b.client_id);
  EXPECT_EQ(a.client_id.rfind("plant-sink-plant-", 0), 0u);
  SinkOptions c = a;
  c.mqtt_uri = "ssl://[::1]:8883";
  EXPECT_NO_THROW(validate_sink_options(c));
  c.mqtt_uri = "tcp://broker:0";
  EXPECT_THROW(validate_sink_options(c), InvalidInput);
}

}  // namespace
}  // namespace pickcell::plant

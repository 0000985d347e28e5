// Topic and payload checks: whatever a broker hands over is untrusted (any
// client that may publish under pickcell/ can send anything).

#include "pickcell/server/plant_sink/plant_message.hpp"

#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>
#include <vector>

#include "pickcell/core/errors.hpp"
#include "pickcell/core/json_input.hpp"

namespace pickcell::plant {

using json = nlohmann::json;

namespace {

std::vector<std::string> split_topic(const std::string& topic) {
  std::vector<std::string> levels;
  std::size_t start = 0;
  while (true) {
    const std::size_t slash = topic.find('/', start);
    levels.push_back(topic.substr(start, slash == std::string::npos ? slash : slash - start));
    if (slash == std::string::npos) return levels;
    start = slash + 1;
  }
}

// The checks below run for every message a sink takes, several each:
// written out, since std::regex took microseconds per string.

bool is_digit(char c) { return c >= '0' && c <= '9'; }

/// 1 to 64 of A-Z a-z 0-9 _ . -
bool is_level(const std::string& s) {
  if (s.empty() || s.size() > 64) return false;
  for (const char c : s) {
    const bool letter = (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z');
    if (!letter && !is_digit(c) && c != '_' && c != '.' && c != '-') return false;
  }
  return true;
}

/// A positive decimal integer of at most 18 digits (it fits an int64).
bool is_trial_id(const std::string& s) {
  if (s.empty() || s.size() > 18 || s[0] == '0') return false;
  for (const char c : s)
    if (!is_digit(c)) return false;
  return true;
}

/// The two digits at `at` as a number, or -1.
int two_digits(const std::string& s, std::size_t at) {
  if (at + 1 >= s.size() || !is_digit(s[at]) || !is_digit(s[at + 1])) return -1;
  return (s[at] - '0') * 10 + (s[at + 1] - '0');
}

// PostgreSQL's jsonb refuses \u0000 in a string, and a row it refuses would
// fail its whole batch: such a record is turned away here instead.
bool has_nul(const json& j) {
  if (j.is_string()) return j.get_ref<const std::string&>().find('\0') != std::string::npos;
  if (j.is_object()) {
    for (const auto& [key, value] : j.items())
      if (key.find('\0') != std::string::npos || has_nul(value)) return true;
  } else if (j.is_array()) {
    for (const auto& value : j)
      if (has_nul(value)) return true;
  }
  return false;
}

/// The store's format (utc_now): 20YY-MM-DDTHH:MM[:SS[.ffffff]]Z, seconds
/// and fraction optional; years a plant can have, so that a hostile record
/// cannot make a partition per year of the calendar.
bool utc_time(const std::string& s) {
  if (s.size() < 17 || s[0] != '2' || s[1] != '0' || two_digits(s, 2) < 0 || s[4] != '-' ||
      s[7] != '-' || s[10] != 'T' || s[13] != ':')
    return false;
  const int month = two_digits(s, 5), day = two_digits(s, 8);
  const int hour = two_digits(s, 11), minute = two_digits(s, 14);
  if (month < 1 || month > 12 || day < 1 || day > 31 || hour < 0 || hour > 23 || minute < 0 ||
      minute > 59)
    return false;
  std::size_t at = 16;
  if (s[at] == ':') {
    const int second = two_digits(s, at + 1);
    if (second < 0 || second > 59) return false;
    at += 3;
    if (at < s.size() && s[at] == '.') {
      const std::size_t first = ++at;
      while (at < s.size() && is_digit(s[at])) ++at;
      if (at == first || at - first > 6) return false;
    }
  }
  return at + 1 == s.size() && s[at] == 'Z';
}

std::optional<std::string> optional_string(const json& record, const char* key) {
  const auto it = record.find(key);
  if (it == record.end() || it->is_null()) return std::nullopt;
  if (!it->is_string()) throw InvalidInput(std::string(key) + " must be a string or null");
  return it->get<std::string>();
}

std::string string_or_empty(const json& record, const char* key) {
  return optional_string(record, key).value_or("");
}

std::optional<int> optional_int(const json& record, const char* key, int low, int high) {
  const auto it = record.find(key);
  if (it == record.end() || it->is_null()) return std::nullopt;
  if (!it->is_number_integer() || it->get<long long>() < low || it->get<long long>() > high)
    throw InvalidInput(std::string(key) + " must be an integer " + std::to_string(low) + " to " +
                       std::to_string(high));
  return static_cast<int>(it->get<long long>());
}

TrialRow trial_row(const CellPath& cell, std::int64_t trial_id, const json& record,
                   const std::string& payload) {
  if (!record.is_object()) throw InvalidInput("the record is not a JSON object");
  TrialRow row;
  row.cell = cell;
  row.trial_id = trial_id;
  const auto started = optional_string(record, "started_utc");
  if (!started) throw InvalidInput("started_utc is missing");
  if (!utc_time(*started)) throw InvalidInput("started_utc is not an ISO-8601 UTC time");
  row.started_utc = *started;
  row.ended_utc = optional_string(record, "ended_utc");
  if (row.ended_utc && !utc_time(*row.ended_utc))
    throw InvalidInput("ended_utc is not an ISO-8601 UTC time");
  row.recipe = string_or_empty(record, "recipe");
  if (row.recipe.empty()) throw InvalidInput("recipe is missing");
  row.kind = string_or_empty(record, "kind");
  if (row.kind.empty()) row.kind = "meat";  // as the cell's own store: every early trial was meat
  row.strategy = string_or_empty(record, "strategy");
  row.product = string_or_empty(record, "product");
  row.state = string_or_empty(record, "state");
  row.reason = string_or_empty(record, "reason");
  row.outcome = optional_string(record, "outcome");
  if (row.outcome && *row.outcome != "S" && *row.outcome != "FL" && *row.outcome != "FM" &&
      *row.outcome != "FML" && *row.outcome != "aborted")
    throw InvalidInput("outcome must be S, FL, FM, FML, aborted or null");
  // The recipe version, under either name a publisher may give it.
  row.recipe_version = optional_int(record, "recipe_version", 0, std::numeric_limits<int>::max());
  const auto it = record.find("duration_s");
  if (it != record.end() && !it->is_null()) {
    if (!it->is_number() || !std::isfinite(it->get<double>()) || it->get<double>() < 0)
      throw InvalidInput("duration_s must be a non-negative number");
    row.duration_s = it->get<double>();
  }
  row.attempts = optional_int(record, "attempts", 0, 1000);
  row.jumps = optional_int(record, "jumps", 0, 100000);
  // The payload as it came, now known to be one JSON object without NULs:
  // serialising the parsed record again cost as much as parsing it. Both
  // read RFC 8259 JSON; a row jsonb still refused would fail its batch, be
  // retried alone and become a dead letter (postgres_writer).
  row.record_json = payload;
  return row;
}

}  // namespace

std::string start_month(const std::string& started_utc) { return started_utc.substr(0, 7); }

PlantMessage parse_plant_message(const std::string& topic, const std::string& payload) {
  const std::vector<std::string> levels = split_topic(topic);
  // pickcell/<site>/<area>/<line>/<cell>/trial/<id> | oee | state
  if (levels.size() < 6 || levels[0] != "pickcell")
    return BadMessage{"topic", "the topic is not pickcell/<site>/<area>/<line>/<cell>/..."};
  for (std::size_t i = 1; i <= 4; ++i)
    if (!is_level(levels[i]))
      return BadMessage{"topic", "a cell level of the topic is not 1 to 64 of A-Z a-z 0-9 _ . -"};
  const CellPath cell{levels[1], levels[2], levels[3], levels[4]};
  const std::string& what = levels[5];
  if ((what == "oee" || what == "state") && levels.size() == 6) {
    if (payload.empty()) return BadMessage{"json", "an empty " + what + " message"};
    json document;
    try {
      document = parse_json_input(payload, what);
    } catch (const InvalidInput&) {
      // A state may be a bare word ("offline", the last will).
      if (what == "state" && is_level(payload))
        return CellDocument{cell, what, json(payload).dump(), std::nullopt};
      return BadMessage{"json", "the " + what + " message is not JSON"};
    }
    if (has_nul(document)) return BadMessage{"json", "a string holds a NUL character"};
    if (what == "state") return CellDocument{cell, what, document.dump(), std::nullopt};
    // An oee document without its times cannot be ordered against the one
    // stored, nor its periods kept: it is not stored at all.
    try {
      OeeDocument oee = parse_oee_document(document);
      return CellDocument{cell, what, document.dump(), std::move(oee)};
    } catch (const InvalidInput& e) {
      return BadMessage{"field", std::string("the oee document: ") + e.what()};
    } catch (const json::exception&) {
      return BadMessage{"field", "the oee document: a field has the wrong type"};
    }
  }
  if (what != "trial" || levels.size() != 7)
    return BadMessage{"topic", "the topic is not .../trial/<id>, .../oee or .../state"};
  if (!is_trial_id(levels[6]))
    return BadMessage{"topic", "the trial id in the topic is not a positive integer"};
  const std::int64_t trial_id = std::stoll(levels[6]);
  json record;
  try {
    record = parse_json_input(payload, "the record");
  } catch (const InvalidInput& e) {
    return BadMessage{"json", e.what()};
  }
  if (has_nul(record)) return BadMessage{"json", "a string holds a NUL character"};
  try {
    return trial_row(cell, trial_id, record, payload);
  } catch (const InvalidInput& e) {
    return BadMessage{"field", e.what()};
  } catch (const json::exception&) {
    return BadMessage{"field", "a field has the wrong type"};
  }
}

}  // namespace pickcell::plant

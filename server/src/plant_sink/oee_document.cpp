// The checks of an oee document. Anyone who may publish under pickcell/ can
// send one, so every figure that becomes a column is checked for type,
// range and consistency (the shape oee_json gives), and a period that fails
// is left out rather than stored as figures that cannot be.

#include "pickcell/server/plant_sink/oee_document.hpp"

#include <cmath>
#include <nlohmann/json.hpp>
#include <regex>
#include <set>

#include "pickcell/core/errors.hpp"

namespace pickcell::plant {

using json = nlohmann::json;

namespace {

// 2000-01-01 and 2100-01-01: times the plant can have, and PostgreSQL accepts.
constexpr UtcMs kEarliest = 946'684'800'000;
constexpr UtcMs kLatest = 4'102'444'800'000;
// Sums of milliseconds in seconds: rounding may put execute_s a hair over planned_s.
constexpr double kSlackS = 1e-6;

const json& field(const json& object, const char* key) {
  const auto it = object.find(key);
  if (it == object.end()) throw InvalidInput(std::string(key) + " is missing");
  return *it;
}

UtcMs time_field(const json& object, const char* key) {
  const json& v = field(object, key);
  const auto at = v.is_string() ? parse_utc(v.get_ref<const std::string&>()) : std::nullopt;
  if (!at || *at < kEarliest || *at >= kLatest)
    throw InvalidInput(std::string(key) + " is not a UTC time of 2000 to 2099");
  return *at;
}

double seconds_field(const json& object, const char* key) {
  const json& v = field(object, key);
  if (!v.is_number() || !std::isfinite(v.get<double>()) || v.get<double>() < 0)
    throw InvalidInput(std::string(key) + " must be a non-negative number");
  return v.get<double>();
}

long count_field(const json& object, const char* key) {
  const json& v = field(object, key);
  // A day holds at most 86 400 000 picks of a millisecond: far under this.
  if (!v.is_number_integer() || v.get<long long>() < 0 || v.get<long long>() > 1'000'000'000)
    throw InvalidInput(std::string(key) + " must be an integer 0 to 1000000000");
  return static_cast<long>(v.get<long long>());
}

/// null (or absent: nothing to divide by) or a finite number >= 0, at most
/// `high` when given.
std::optional<double> ratio_field(const json& object, const char* key,
                                  std::optional<double> high = std::nullopt) {
  const auto it = object.find(key);
  if (it == object.end() || it->is_null()) return std::nullopt;
  if (!it->is_number() || !std::isfinite(it->get<double>()) || it->get<double>() < 0 ||
      (high && it->get<double>() > *high + kSlackS))
    throw InvalidInput(std::string(key) + (high ? " must be null or a number from 0 to 1"
                                                : " must be null or a non-negative number"));
  return it->get<double>();
}

OeePeriod period(const json& g, const OeeDocument& doc) {
  if (!g.is_object()) throw InvalidInput("is not an object");
  OeePeriod p;
  const json& day = field(g, "day");
  static const std::regex date(R"(20[0-9]{2}-[0-9]{2}-[0-9]{2})");
  if (!day.is_string() || !std::regex_match(day.get_ref<const std::string&>(), date) ||
      !parse_utc(day.get_ref<const std::string&>()))
    throw InvalidInput("day is not a date YYYY-MM-DD");
  p.day = day.get<std::string>();
  const json& shift = field(g, "shift");
  static const std::regex name(R"([A-Za-z0-9_\-]{1,32})");  // validate_shifts' names
  if (doc.group_by == "day") {
    if (!shift.is_null()) throw InvalidInput("shift must be null when grouped by day");
  } else if (!shift.is_string() || !std::regex_match(shift.get_ref<const std::string&>(), name)) {
    throw InvalidInput("shift is not a shift's name (1 to 32 of A-Z a-z 0-9 _ -)");
  } else {
    p.shift = shift.get<std::string>();
  }
  const json& group = field(g, "group");
  p.group = p.shift ? p.day + "/" + *p.shift : p.day;
  if (!group.is_string() || group.get_ref<const std::string&>() != p.group)
    throw InvalidInput("group is not day/shift (or the day)");
  p.from = time_field(g, "from_utc");
  p.to = time_field(g, "to_utc");
  if (p.to <= p.from) throw InvalidInput("to_utc is not after from_utc");
  if (p.from < doc.from || p.to > doc.to)
    throw InvalidInput("from_utc to to_utc is outside the document's range");
  // A shift belongs to the day it starts, and lasts under 24 h: a period
  // starts on its day or, past midnight, on the next.
  const UtcMs day_at = *parse_utc(p.day);
  if (p.from < day_at || p.from >= day_at + 2 * kMsPerDay)
    throw InvalidInput("from_utc is not on its day (or the next, past midnight)");
  p.planned_s = seconds_field(g, "planned_s");
  p.execute_s = seconds_field(g, "execute_s");
  if (p.planned_s > static_cast<double>(p.to - p.from) / 1000.0 + kSlackS)
    throw InvalidInput("planned_s is longer than from_utc to to_utc");
  if (p.execute_s > p.planned_s + kSlackS) throw InvalidInput("execute_s is more than planned_s");
  p.trials = count_field(g, "trials");
  p.s = count_field(g, "s");
  p.fl = count_field(g, "fl");
  p.fm = count_field(g, "fm");
  p.fml = count_field(g, "fml");
  if (p.s + p.fl + p.fm + p.fml != p.trials) throw InvalidInput("s + fl + fm + fml is not trials");
  p.picks_per_min = ratio_field(g, "picks_per_min");
  p.rated_picks_per_min = ratio_field(g, "rated_picks_per_min");
  p.availability = ratio_field(g, "availability", 1.0);
  p.performance = ratio_field(g, "performance");
  p.quality = ratio_field(g, "quality", 1.0);
  p.oee = ratio_field(g, "oee");
  return p;
}

}  // namespace

OeeDocument parse_oee_document(const json& document) {
  if (!document.is_object()) throw InvalidInput("is not a JSON object");
  OeeDocument doc;
  const json& group_by = field(document, "group_by");
  if (group_by != "shift" && group_by != "day") throw InvalidInput("group_by is not shift or day");
  doc.group_by = group_by.get<std::string>();
  doc.from = time_field(document, "from_utc");
  doc.to = time_field(document, "to_utc");
  if (doc.to < doc.from) throw InvalidInput("to_utc is before from_utc");
  const json& groups = field(document, "groups");
  if (!groups.is_array()) throw InvalidInput("groups is not an array");
  std::set<UtcMs> starts;  // the table's key: one period per start
  for (std::size_t i = 0; i < groups.size(); ++i) {
    const std::string at = "groups/" + std::to_string(i) + ": ";
    try {
      OeePeriod p = period(groups[i], doc);
      if (!starts.insert(p.from).second) throw InvalidInput("from_utc is another group's from_utc");
      doc.periods.push_back(std::move(p));
    } catch (const InvalidInput& e) {
      doc.skipped.push_back(at + e.what());
    }
  }
  return doc;
}

}  // namespace pickcell::plant

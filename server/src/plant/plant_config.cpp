#include "pickcell/server/plant/plant_config.hpp"

#include <fstream>
#include <regex>
#include <set>

#include "pickcell/core/errors.hpp"
#include "pickcell/core/text_input.hpp"

namespace pickcell::server {
namespace {

using json = nlohmann::json;

std::string string_at(const json& v, const std::string& at) {
  if (!v.is_string()) throw InvalidInput(at + ": must be a string", at);
  return v.get<std::string>();
}

/// A topic level: no MQTT wildcards or separators, nothing a consumer must quote.
bool topic_level(const std::string& s) {
  static const std::regex level(R"([A-Za-z0-9_-]{1,64})");
  return std::regex_match(s, level);
}

}  // namespace

MqttConfig mqtt_config(const json& object, const std::string& pointer) {
  if (!object.is_object()) throw InvalidInput(pointer + ": must be an object", pointer);
  static const std::set<std::string> known = {
      "uri",     "client_id", "username",        "password_file",
      "ca_file", "path",      "outbox_max_rows", "reconnect_max_s"};
  MqttConfig c;
  std::string path;
  for (const auto& [key, v] : object.items()) {
    const std::string at = pointer + "/" + key;
    if (!known.count(key)) throw InvalidInput(at + ": unknown setting", at);
    if (key == "uri") c.uri = string_at(v, at);
    if (key == "client_id") c.client_id = string_at(v, at);
    if (key == "username") c.username = string_at(v, at);
    if (key == "password_file") c.password_file = string_at(v, at);
    if (key == "ca_file") c.ca_file = string_at(v, at);
    if (key == "path") path = string_at(v, at);
    if (key == "outbox_max_rows") {
      if (!v.is_number_integer() || v.get<std::int64_t>() < 1 || v.get<std::int64_t>() > 100000000)
        throw InvalidInput(at + ": must be a whole number from 1 to 100000000", at);
      c.outbox_max_rows = v.get<std::int64_t>();
    }
    if (key == "reconnect_max_s") {
      if (!v.is_number() || v.get<double>() < 0.1 || v.get<double>() > 3600)
        throw InvalidInput(at + ": must be a number of seconds from 0.1 to 3600", at);
      c.reconnect_max_s = v.get<double>();
    }
  }
  // tcp://host[:port] or ssl://host[:port]; a host name, IPv4 or [IPv6].
  static const std::regex uri(
      R"((tcp|ssl)://([A-Za-z0-9.-]{1,253}|\[[0-9A-Fa-f:.]{2,45}\])(:([0-9]{1,5}))?)");
  std::smatch m;
  if (c.uri.empty())
    throw InvalidInput(pointer + "/uri: the broker's URI is required", pointer + "/uri");
  if (!std::regex_match(c.uri, m, uri) ||
      (m[4].matched && (std::stoi(m[4].str()) < 1 || std::stoi(m[4].str()) > 65535))) {
    throw InvalidInput(pointer + "/uri: \"" + printable(c.uri) +
                           "\" is not tcp://host[:port] or ssl://host[:port]",
                       pointer + "/uri");
  }
  if (path.empty())
    throw InvalidInput(pointer + "/path: site/area/line/cell is required", pointer + "/path");
  std::vector<std::string> levels;
  std::size_t start = 0;
  for (;;) {
    const std::size_t slash = path.find('/', start);
    levels.push_back(path.substr(start, slash == std::string::npos ? slash : slash - start));
    if (slash == std::string::npos) break;
    start = slash + 1;
  }
  if (levels.size() != 4 || !std::all_of(levels.begin(), levels.end(), topic_level)) {
    throw InvalidInput(pointer + "/path: \"" + printable(path) +
                           "\" must be site/area/line/cell, each 1 to 64 letters, digits, - or _",
                       pointer + "/path");
  }
  c.site = levels[0];
  c.area = levels[1];
  c.line = levels[2];
  c.cell = levels[3];
  static const std::regex client(R"([A-Za-z0-9_-]{1,64})");
  if (c.client_id.empty())
    c.client_id = "pickcell-" + c.site + "-" + c.area + "-" + c.line + "-" + c.cell;
  if (!std::regex_match(c.client_id, client)) {
    throw InvalidInput(pointer + "/client_id: 1 to 64 letters, digits, - or _",
                       pointer + "/client_id");
  }
  if (!c.ca_file.empty() && !c.tls())
    throw InvalidInput(pointer + "/ca_file: a CA file needs an ssl:// uri", pointer + "/ca_file");
  if (!c.password_file.empty() && c.username.empty()) {
    throw InvalidInput(pointer + "/username: a password_file needs a username",
                       pointer + "/username");
  }
  return c;
}

std::vector<plant::Shift> shifts_config(const json& list, const std::string& pointer) {
  if (!list.is_array()) throw InvalidInput(pointer + ": must be a list of shifts", pointer);
  if (list.size() > 24) throw InvalidInput(pointer + ": at most 24 shifts", pointer);
  std::vector<plant::Shift> shifts;
  for (std::size_t i = 0; i < list.size(); ++i) {
    const std::string at = pointer + "/" + std::to_string(i);
    const json& item = list[i];
    if (!item.is_object()) throw InvalidInput(at + ": must be an object", at);
    plant::Shift shift;
    for (const auto& [key, v] : item.items()) {
      const std::string field = at + "/" + key;
      if (key != "name" && key != "start" && key != "end")
        throw InvalidInput(field + ": unknown setting", field);
      const std::string value = string_at(v, field);
      if (key == "name") {
        shift.name = value;
        continue;
      }
      const auto minutes = plant::parse_clock_minutes(value);
      if (!minutes) {
        throw InvalidInput(field + ": \"" + printable(value) + "\" is not a time HH:MM (UTC)",
                           field);
      }
      (key == "start" ? shift.start_min : shift.end_min) = *minutes;
    }
    for (const char* required : {"name", "start", "end"}) {
      if (!item.contains(required))
        throw InvalidInput(at + "/" + required + ": required", at + "/" + required);
    }
    shifts.push_back(shift);
  }
  try {
    plant::validate_shifts(shifts);
  } catch (const InvalidInput& e) {
    throw InvalidInput(pointer + e.field() + ": " + e.what(), pointer + e.field());
  }
  return shifts;
}

std::string read_mqtt_password(const MqttConfig& config) {
  if (config.password_file.empty()) return "";
  std::ifstream in(config.password_file);
  std::string line;
  if (!in || !std::getline(in, line)) {
    throw InvalidInput("/mqtt/password_file: cannot read " + config.password_file.string(),
                       "/mqtt/password_file");
  }
  if (!line.empty() && line.back() == '\r') line.pop_back();
  return line;
}

}  // namespace pickcell::server

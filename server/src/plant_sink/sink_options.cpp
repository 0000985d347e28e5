// The sink's settings from a config file, and their checks.

#include "pickcell/server/plant_sink/sink_options.hpp"

#include <libpq-fe.h>
#include <unistd.h>

#include <cctype>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <regex>

#include "pickcell/core/errors.hpp"
#include "pickcell/core/text_input.hpp"
#include "pickcell/server/json_file.hpp"

namespace pickcell::plant {

using json = nlohmann::json;

namespace {

std::string string_key(const json& value, const std::string& key) {
  if (!value.is_string()) throw InvalidInput(key + " must be a string", key);
  return value.get<std::string>();
}

long long integer_key(const json& value, const std::string& key, long long low, long long high) {
  if (!value.is_number_integer()) throw InvalidInput(key + " must be an integer", key);
  const long long v = value.get<long long>();
  if (v < low || v > high)
    throw InvalidInput(key + " = " + std::to_string(v) + " is out of range; allowed " +
                           std::to_string(low) + " to " + std::to_string(high),
                       key);
  return v;
}

std::string host_name() {
  char name[256] = {};
  if (gethostname(name, sizeof name - 1) != 0 || name[0] == '\0') return "localhost";
  return name;
}

}  // namespace

void apply_sink_config_file(const std::filesystem::path& path, SinkOptions& options) {
  const json config = read_json_file(path, path.string());
  if (!config.is_object()) throw InvalidInput(path.string() + ": must be a JSON object");
  for (const auto& [key, value] : config.items()) {
    if (key == "mqtt")
      options.mqtt_uri = string_key(value, key);
    else if (key == "mqtt_ca_file")
      options.mqtt_ca_file = string_key(value, key);
    else if (key == "postgres")
      options.postgres = string_key(value, key);
    else if (key == "group")
      options.group = string_key(value, key);
    else if (key == "client_id")
      options.client_id = string_key(value, key);
    else if (key == "metrics_host")
      options.metrics_host = string_key(value, key);
    else if (key == "metrics_port")
      options.metrics_port = static_cast<int>(integer_key(value, key, -1, 65535));
    else if (key == "batch")
      options.batch = static_cast<int>(integer_key(value, key, 1, 10000));
    else if (key == "linger_ms")
      options.linger = std::chrono::milliseconds(integer_key(value, key, 0, 10000));
    else if (key == "queue")
      options.queue = static_cast<int>(integer_key(value, key, 1, 1000000));
    else if (key == "spool")
      options.spool = string_key(value, key);
    else if (key == "spool_sync") {
      const auto sync = spool_sync_from(string_key(value, key));
      if (!sync) throw InvalidInput("spool_sync must be \"normal\" or \"full\"", key);
      options.spool_sync = *sync;
    } else if (key == "session_expiry_s")
      options.session_expiry = std::chrono::seconds(integer_key(value, key, 0, 4294967295LL));
    else
      throw InvalidInput(
          path.string() + ": unknown key \"" + printable(key, 64) +
              "\"; known: mqtt, mqtt_ca_file, postgres, group, client_id, metrics_host, "
              "metrics_port, batch, linger_ms, queue, session_expiry_s, spool, spool_sync",
          key);
  }
}

void validate_sink_options(SinkOptions& options) {
  // Only what paho dials and a person would write: a scheme, a host, a port.
  static const std::regex uri(R"((tcp|ssl)://([A-Za-z0-9.\-]+|\[[0-9A-Fa-f:.]+\]):([0-9]{1,5}))");
  std::smatch m;
  if (options.mqtt_uri.empty()) throw InvalidInput("--mqtt is required (tcp://host:port)", "mqtt");
  if (!std::regex_match(options.mqtt_uri, m, uri) || std::stoi(m[3].str()) < 1 ||
      std::stoi(m[3].str()) > 65535)
    throw InvalidInput("--mqtt \"" + printable(options.mqtt_uri, 128) +
                           "\" is not a broker URI; expected tcp://host:port or ssl://host:port",
                       "mqtt");
  // The broker's session is (broker, client id): the default spool is named after both.
  std::string broker_host = m[2].str();
  for (char& c : broker_host)
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '.' && c != '-') c = '_';
  const std::string broker_port = m[3].str();
  if (!options.mqtt_ca_file.empty()) {
    if (options.mqtt_uri.rfind("ssl://", 0) != 0)
      throw InvalidInput("--mqtt-ca needs an ssl:// broker URI", "mqtt_ca_file");
    if (!std::ifstream(options.mqtt_ca_file))
      throw InvalidInput(
          "--mqtt-ca " + printable(options.mqtt_ca_file.string(), 256) + " cannot be read",
          "mqtt_ca_file");
  }
  if (options.postgres.find_first_not_of(" \t\r\n") == std::string::npos)
    throw InvalidInput("--postgres is required (a libpq conninfo, e.g. \"host=db dbname=plant\")",
                       "postgres");
  char* error = nullptr;
  PQconninfoOption* parsed = PQconninfoParse(options.postgres.c_str(), &error);
  if (parsed == nullptr) {
    std::string why = error ? printable(error, 160) : "cannot be parsed";
    PQfreemem(error);
    while (!why.empty() && (why.back() == '\n' || why.back() == ' ')) why.pop_back();
    throw InvalidInput("--postgres is not a conninfo: " + why, "postgres");
  }
  PQconninfoFree(parsed);
  // The group is one topic level: no wildcards, no separators.
  static const std::regex word(R"([A-Za-z0-9_\-]{1,64})");
  if (!std::regex_match(options.group, word))
    throw InvalidInput("--group must be 1 to 64 of A-Z a-z 0-9 _ -", "group");
  if (options.batch < 1 || options.batch > 10000)
    throw InvalidInput("--batch must be 1 to 10000", "batch");
  // The config file's ranges (apply_sink_config_file), for the flags.
  if (options.queue < 1 || options.queue > 1000000)
    throw InvalidInput("--queue must be 1 to 1000000", "queue");
  if (options.linger.count() < 0 || options.linger.count() > 10000)
    throw InvalidInput("--linger-ms must be 0 to 10000", "linger_ms");
  if (options.queue < options.batch)
    throw InvalidInput("queue must hold at least one batch", "queue");
  if (options.metrics_port < -1 || options.metrics_port > 65535)
    throw InvalidInput("--metrics-port must be 0 to 65535 (0: any free port, -1: none)",
                       "metrics_port");
  if (options.client_id.empty())
    options.client_id = "plant-sink-" + options.group + "-" + host_name();
  static const std::regex id(R"([A-Za-z0-9_.\-]{1,128})");
  if (!std::regex_match(options.client_id, id))
    throw InvalidInput("--client-id must be 1 to 128 of A-Z a-z 0-9 _ . -", "client_id");
  if (options.spool.empty()) {
    // systemd may list several directories, colon-separated: the first is ours.
    const char* state = std::getenv("STATE_DIRECTORY");
    std::string dir = state != nullptr ? std::string(state) : std::string();
    dir = dir.substr(0, dir.find(':'));
    options.spool = (dir.empty() ? std::filesystem::path(".") : std::filesystem::path(dir)) /
                    (options.client_id + "." + broker_host + "." + broker_port + ".spool");
  }
}

}  // namespace pickcell::plant

#pragma once
// What `pickcell plant-sink` is told: the broker, the database, its share group
// and its batching. From flags, a JSON config file, or both (flags win).

#include <chrono>
#include <filesystem>
#include <string>

#include "pickcell/server/plant_sink/spool.hpp"

namespace pickcell::plant {

/// The sink's settings. `validate_sink_options` checks them all at once.
struct SinkOptions {
  std::string mqtt_uri;  ///< tcp://host:port or ssl://host:port
  /// PEM CA the broker's certificate is checked with (ssl:// only; without
  /// it, the system's CAs).
  std::filesystem::path mqtt_ca_file;
  std::string postgres;         ///< a libpq conninfo ("host=... port=... dbname=...") or URI
  std::string group = "plant";  ///< the MQTT 5 share group: sinks in one group split the load
  std::string client_id;        ///< stable across restarts (the broker keeps its session)
  std::string metrics_host = "127.0.0.1";
  int metrics_port = 9464;               ///< 0: any free port; -1: no /metrics
  int batch = 200;                       ///< rows per transaction at most
  std::chrono::milliseconds linger{20};  ///< longest a received record waits for its batch
  /// Received records held in the spool before paho's delivery (and so the
  /// broker) waits.
  int queue = 2000;
  /// The durable spool (spool.hpp). Empty: `<client_id>.<broker host>.<broker
  /// port>.spool` in $STATE_DIRECTORY (systemd's StateDirectory=) or else the
  /// working directory: one spool per broker session, which is what it holds
  /// the records of (and so two sinks with one client id for two brokers, or
  /// two test runs side by side, never share one).
  std::filesystem::path spool;
  /// The spool's durability (SpoolSync: normal, or full for an fsync per record).
  SpoolSync spool_sync = SpoolSync::kNormal;
  std::chrono::seconds session_expiry{24 *
                                      3600};     ///< how long the broker keeps a gone sink's share
  std::chrono::milliseconds backoff_min{200};    ///< reconnection: first wait, doubling
  std::chrono::milliseconds backoff_max{10000};  ///< to at most this
};

/// Reads a JSON config file into `options`: keys mqtt, mqtt_ca_file, postgres, group,
/// client_id, metrics_host, metrics_port, batch, linger_ms, queue,
/// session_expiry_s, spool, spool_sync. Throws InvalidInput (unknown key, wrong type, not JSON)
/// or IoError (unreadable).
void apply_sink_config_file(const std::filesystem::path& path, SinkOptions& options);

/// Checks the settings together; throws InvalidInput naming the first bad one
/// (a malformed URI, an empty or unparsable conninfo, a batch of 0, ...). Fills
/// an empty client id with `plant-sink-<group>-<host name>` and an empty spool
/// with its default. Whether the spool can be opened is PlantSink's check.
void validate_sink_options(SinkOptions& options);

}  // namespace pickcell::plant

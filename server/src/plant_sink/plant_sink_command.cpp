// `pickcell plant-sink`: flags (or a config file) in, the sink running until
// SIGINT/SIGTERM.

#include <spdlog/cfg/env.h>
#include <spdlog/spdlog.h>

#include <boost/asio/io_context.hpp>
#include <boost/asio/signal_set.hpp>
#include <iostream>

#include "pickcell/core/errors.hpp"
#include "pickcell/server/buffered_stderr_sink.hpp"
#include "pickcell/server/cli_commands.hpp"
#include "pickcell/server/plant_sink/plant_sink.hpp"

namespace pickcell::cli {
namespace {

struct PlantSinkFlags {
  std::string config;
  plant::SinkOptions options;
  long long linger_ms = 0;  ///< SinkOptions::linger, as the flag gives it
  std::string spool_sync;   ///< normal | full
};

int run_plant_sink(const PlantSinkFlags& flags, CLI::App& command) {
  auto logger =
      std::make_shared<spdlog::logger>("pickcell", std::make_shared<server::BufferedStderrSink>());
  logger->flush_on(spdlog::level::info);
  logger->set_pattern("%Y-%m-%dT%H:%M:%S.%eZ %l %v", spdlog::pattern_time_type::utc);
  spdlog::set_default_logger(logger);
  spdlog::cfg::load_env_levels();
  plant::SinkOptions options;
  try {
    if (!flags.config.empty()) plant::apply_sink_config_file(flags.config, options);
    // Flags given on the command line win over the file.
    const plant::SinkOptions& f = flags.options;
    if (command.count("--mqtt")) options.mqtt_uri = f.mqtt_uri;
    if (command.count("--mqtt-ca")) options.mqtt_ca_file = f.mqtt_ca_file;
    if (command.count("--postgres")) options.postgres = f.postgres;
    if (command.count("--group")) options.group = f.group;
    if (command.count("--client-id")) options.client_id = f.client_id;
    if (command.count("--metrics-host")) options.metrics_host = f.metrics_host;
    if (command.count("--metrics-port")) options.metrics_port = f.metrics_port;
    if (command.count("--batch")) options.batch = f.batch;
    if (command.count("--spool")) options.spool = f.spool;
    if (command.count("--queue")) options.queue = f.queue;
    if (command.count("--linger-ms")) options.linger = std::chrono::milliseconds(flags.linger_ms);
    if (command.count("--spool-sync")) {
      const auto sync = plant::spool_sync_from(flags.spool_sync);
      if (!sync) throw InvalidInput("--spool-sync must be normal or full", "spool_sync");
      options.spool_sync = *sync;
    }
    plant::validate_sink_options(options);
  } catch (const pickcell::Error& e) {
    std::cerr << "pickcell plant-sink: " << e.what() << "\n";
    return kExitBadInput;
  }
  try {
    boost::asio::io_context signal_io;
    boost::asio::signal_set signals(signal_io, SIGINT, SIGTERM);
    plant::PlantSink sink(options);
    if (options.metrics_port >= 0)
      spdlog::info("plant-sink: /metrics on http://{}:{}/metrics", options.metrics_host,
                   sink.metrics_port());
    signals.async_wait([&](boost::system::error_code ec, int signal) {
      if (!ec)
        spdlog::info("plant-sink: signal {}: storing what was received, then stopping", signal);
    });
    signal_io.run();
    sink.stop();
    const plant::SinkStats s = sink.stats();
    spdlog::info("plant-sink: stopped; {} received, {} stored, {} duplicates, {} bad", s.received,
                 s.inserted, s.duplicates, s.bad);
    return 0;
  } catch (const pickcell::IoError& e) {
    std::cerr << "pickcell plant-sink: " << e.what() << "\n";
    return kExitBadInput;
  }
}

}  // namespace

CommandRunner add_plant_sink_command(CLI::App& app) {
  auto flags = std::make_shared<PlantSinkFlags>();
  CLI::App* command = app.add_subcommand(
      "plant-sink", "collect the cells' trial records from MQTT into the plant PostgreSQL");
  plant::SinkOptions& o = flags->options;
  command->add_option("--mqtt", o.mqtt_uri, "broker URI, tcp://host:port or ssl://host:port");
  command->add_option("--mqtt-ca", o.mqtt_ca_file,
                      "PEM CA file the broker's certificate is checked with (ssl:// only)");
  command->add_option("--postgres", o.postgres, "libpq conninfo, e.g. \"host=db dbname=plant\"");
  command->add_option("--config", flags->config, "JSON file with the same settings (flags win)");
  command->add_option("--group", o.group, "MQTT 5 share group; sinks in one group split the load")
      ->capture_default_str();
  command->add_option("--client-id", o.client_id,
                      "MQTT client id, stable across restarts (default plant-sink-GROUP-HOST)");
  command->add_option("--metrics-host", o.metrics_host, "address /metrics listens on")
      ->capture_default_str();
  command->add_option("--metrics-port", o.metrics_port, "0: any free port, -1: no /metrics")
      ->capture_default_str();
  command->add_option("--batch", o.batch, "records per transaction at most")->capture_default_str();
  command
      ->add_option("--queue", o.queue,
                   "records received and not yet committed, at most, before the broker waits")
      ->capture_default_str();
  flags->linger_ms = o.linger.count();
  command
      ->add_option("--linger-ms", flags->linger_ms,
                   "longest a received record waits for its batch to fill")
      ->capture_default_str();
  command
      ->add_option("--spool-sync", flags->spool_sync,
                   "normal: an append survives the sink being killed; full: also a power cut "
                   "(an fsync per record)")
      ->default_str("normal");
  command->add_option("--spool", o.spool,
                      "SQLite file holding what was received until it is committed (default "
                      "CLIENT_ID.BROKER_HOST.BROKER_PORT.spool in $STATE_DIRECTORY or the working "
                      "directory)");
  return [flags, command] { return run_plant_sink(*flags, *command); };
}

}  // namespace pickcell::cli

// `pickcell serve`: the operator server on the cell the config names (the
// simulated one by default; real devices from the config's `drivers`).

#include <spdlog/cfg/env.h>
#include <spdlog/spdlog.h>

#include <boost/asio/signal_set.hpp>
#include <iostream>
#include <thread>

#include "pickcell/core/errors.hpp"
#include "pickcell/server/buffered_stderr_sink.hpp"
#include "pickcell/server/cli_commands.hpp"
#include "pickcell/server/pickcell_server.hpp"

namespace pickcell::cli {
namespace {

struct ServeOptions {
  std::string config;
  std::string host, db, web, speed;
  int port = -1;
  std::uint64_t seed = 0;
  bool seed_set = false;
};

int run_serve(const ServeOptions& options, CLI::App& command) {
  // Logs go to stderr, buffered (see BufferedStderrSink); stdout carries what
  // a person must read (the password). SPDLOG_LEVEL=warn (or debug, ...) sets
  // the level.
  auto logger =
      std::make_shared<spdlog::logger>("pickcell", std::make_shared<server::BufferedStderrSink>());
  logger->flush_on(spdlog::level::warn);
  logger->set_pattern("%Y-%m-%dT%H:%M:%S.%eZ %l %v", spdlog::pattern_time_type::utc);
  spdlog::set_default_logger(logger);
  spdlog::flush_every(std::chrono::seconds(1));
  spdlog::cfg::load_env_levels();
  try {
    server::ServerConfig config;
    if (!options.config.empty()) server::apply_config_file(options.config, config);
    // Flags given on the command line win over the file.
    if (command.count("--host")) config.host = options.host;
    if (command.count("--port")) config.port = static_cast<unsigned short>(options.port);
    if (command.count("--db")) config.db = options.db;
    if (command.count("--web")) config.web = options.web;
    if (command.count("--speed")) config.speed = server::parse_speed(options.speed);
    if (command.count("--seed")) config.seed = options.seed;

    server::PickcellServer server(config);
    if (const auto& password = server.generated_admin_password()) {
      std::cout << "pickcell: created the user admin with the password " << *password
                << "\n(shown once; set PICKCELL_ADMIN_PASSWORD to choose it)" << std::endl;
    }
    // Signals are taken on a thread of their own, so that shutdown can wait on
    // the I/O threads it stops.
    boost::asio::io_context signal_io;
    boost::asio::signal_set signals(signal_io, SIGINT, SIGTERM);
    signals.async_wait([&](boost::system::error_code ec, int signal) {
      if (!ec) spdlog::info("signal {}: shutting down", signal);
    });
    server.start();
    std::cout << "pickcell: serving " << (config.tls ? "https" : "http") << "://" << config.host
              << ":" << server.port() << std::endl;
    signal_io.run();
    server.shutdown();
    return 0;
  } catch (const pickcell::Error& e) {
    std::cerr << "pickcell serve: " << e.what() << "\n";
    return kExitBadInput;
  }
}

}  // namespace

CommandRunner add_serve_command(CLI::App& app) {
  auto options = std::make_shared<ServeOptions>();
  CLI::App* serve = app.add_subcommand(
      "serve",
      "Run the operator server (REST, WebSocket, web console) on the cell: simulated, or "
      "the real devices the config's drivers name");
  serve->add_option("--config", options->config, "JSON config file (limits, drivers, ...)");
  serve->add_option("--host", options->host, "Address to listen on (default 127.0.0.1)");
  serve->add_option("--port", options->port, "Port (default 8080; 0 picks a free one)")
      ->check(CLI::Range(0, 65535));
  serve->add_option("--db", options->db, "Trial database (default pickcell.db)");
  serve->add_option("--web", options->web, "Folder of the web console (default web/public)");
  serve->add_option("--speed", options->speed,
                    "Sim speed: 1 = real time, N, or max (real devices: always 1)");
  serve->add_option("--seed", options->seed, "Seed of the simulated cell");
  return [options, serve] { return run_serve(*options, *serve); };
}

}  // namespace pickcell::cli

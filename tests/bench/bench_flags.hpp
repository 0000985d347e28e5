// How the benchmarks with flags of their own read them: CLI11, so --help
// lists them and a bad value is a message and exit 2, as for pickcell.

#pragma once

#include <CLI/CLI.hpp>
#include <optional>

namespace pickcell::bench {

/// Parses `argv` into `app`'s options. Empty when the benchmark runs; else
/// the exit code main returns (0 after --help, 2 after a bad flag, with
/// CLI11's message printed).
inline std::optional<int> parse_flags(CLI::App& app, int argc, char** argv) {
  try {
    app.parse(argc, argv);
    return std::nullopt;
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
}

/// The sink side both plant benchmarks set: the sinks in the share group,
/// their rows per transaction, and PostgreSQL without fsync for the smokes.
inline void add_sink_flags(CLI::App& app, int& sinks, int& batch, bool& fast_db) {
  app.add_option("--sinks", sinks, "plant sinks in the share group")
      ->check(CLI::Range(1, 16))
      ->capture_default_str();
  app.add_option("--batch", batch, "a sink's rows per transaction")
      ->check(CLI::Range(1, 100000))
      ->capture_default_str();
  app.add_flag("--fast-db", fast_db, "PostgreSQL with fsync off (the ctest smoke)");
}

}  // namespace pickcell::bench

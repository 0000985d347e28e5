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

}  // namespace pickcell::bench

#pragma once
// The `pickcell` subcommands. Each registers itself on the CLI11 app and returns
// the process exit code when run: 0 on success, 2 for bad input (unreadable file,
// wrong format, bad recipe), 1 for anything unexpected.

#include <CLI/CLI.hpp>
#include <functional>

namespace pickcell::cli {

/// Exit code for input the user can fix.
inline constexpr int kExitBadInput = 2;
/// Exit code for an unexpected internal error.
inline constexpr int kExitInternal = 1;

/// A registered subcommand: the parsed options live in the closure.
using CommandRunner = std::function<int()>;

CommandRunner add_plan_command(CLI::App& app);
CommandRunner add_synth_command(CLI::App& app);
CommandRunner add_sim_command(CLI::App& app);
CommandRunner add_batch_command(CLI::App& app);
CommandRunner add_stats_command(CLI::App& app);
CommandRunner add_export_command(CLI::App& app);
CommandRunner add_db_command(CLI::App& app);  ///< `db check`
CommandRunner add_serve_command(CLI::App& app);
CommandRunner add_user_command(CLI::App& app);
CommandRunner add_token_command(CLI::App& app);
CommandRunner add_reclassify_command(CLI::App& app);
CommandRunner add_drivers_command(CLI::App& app);    ///< `drivers check`
CommandRunner add_vision_command(CLI::App& app);     ///< the food cell's vision on an image
CommandRunner add_deform_command(CLI::App& app);     ///< the three-finger grasp imbalance
CommandRunner add_calibrate_command(CLI::App& app);  ///< the food cell's camera to belt
CommandRunner add_plant_sink_command(CLI::App& app);  ///< MQTT trial records into PostgreSQL
CommandRunner add_sim_plant_command(CLI::App& app);   ///< N simulated cells publishing to MQTT

}  // namespace pickcell::cli

// pickcell: one executable, subcommands per job.

#include <CLI/CLI.hpp>
#include <exception>
#include <iostream>
#include <map>

#include "pickcell/server/cli_commands.hpp"

int main(int argc, char** argv) {
  CLI::App app{"pickcell — the suction-gripper picking cell"};
  app.require_subcommand(1);
  std::map<std::string, pickcell::cli::CommandRunner> commands;
  commands["plan"] = pickcell::cli::add_plan_command(app);
  commands["synth"] = pickcell::cli::add_synth_command(app);
  commands["sim"] = pickcell::cli::add_sim_command(app);
  commands["batch"] = pickcell::cli::add_batch_command(app);
  commands["stats"] = pickcell::cli::add_stats_command(app);
  commands["export"] = pickcell::cli::add_export_command(app);
  commands["db"] = pickcell::cli::add_db_command(app);
  commands["serve"] = pickcell::cli::add_serve_command(app);
  commands["user"] = pickcell::cli::add_user_command(app);
  commands["token"] = pickcell::cli::add_token_command(app);
  commands["reclassify"] = pickcell::cli::add_reclassify_command(app);
  commands["drivers"] = pickcell::cli::add_drivers_command(app);
  commands["vision"] = pickcell::cli::add_vision_command(app);
  commands["deform"] = pickcell::cli::add_deform_command(app);
  commands["calibrate"] = pickcell::cli::add_calibrate_command(app);
  commands["plant-sink"] = pickcell::cli::add_plant_sink_command(app);
  commands["sim-plant"] = pickcell::cli::add_sim_plant_command(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    return pickcell::cli::kExitBadInput;
  }
  try {
    for (const CLI::App* sub : app.get_subcommands()) return commands.at(sub->get_name())();
  } catch (const std::exception& e) {
    std::cerr << "pickcell: internal error: " << e.what() << "\n";
    return pickcell::cli::kExitInternal;
  }
  return pickcell::cli::kExitInternal;
}

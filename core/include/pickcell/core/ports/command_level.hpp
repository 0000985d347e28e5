#pragma once
// The level of host control a robot is driven at (the food paper,
// "Communication handling"): how much of a pick and place one command from
// the host carries. The robot port reports it (RobotArm::command_level), and
// the food cell's link model (core/food/command_link) costs each level.

#include <string_view>

namespace pickcell {

enum class CommandLevel {
  kPrimitive,     ///< each motion segment a command, with its destination and an identifier
  kIntermediate,  ///< fixed-increment motions: only an identifier is sent
  kOperational    ///< one command runs a whole pick and place
};

std::string_view to_string(CommandLevel level);
/// "primitive", "intermediate", "operational"; throws InvalidInput naming them.
CommandLevel command_level_from_string(std::string_view text);

}  // namespace pickcell

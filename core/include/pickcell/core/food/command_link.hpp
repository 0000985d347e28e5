#pragma once
// The host-to-robot link of the food paper ("Communication handling"): the
// host codes each command as text, sends it over the serial line, and the
// robot controller interprets it before it moves. Three levels of host
// control send a pick and place as:
//  - primitive: every motion segment a command with its destination data and
//    an identifier (two approaches with the full destination, four vertical
//    segments with their height, and the gripper's close and open);
//  - intermediate: the same eight commands as identifiers of fixed-increment
//    motions, with only the on-line pick destination as data;
//  - operational: one command, carrying the pick destination, runs the
//    controller's whole pick-and-place subroutine.
//
// The link's parameters (LinkSettings) are derived from the paper's own
// primitive figure: 23.4% of a 2.52 s pick and place is 0.59 s of
// communication for eight commands and twelve values, taking one command's
// interpretation and one value's decoding as equally costly. The other two
// levels' shares are then predictions (tests/core/food/command_link_test).

#include <string_view>

#include "pickcell/core/ports/command_level.hpp"

namespace pickcell::food {

// The levels are the robot port's (ports/command_level.hpp): the robot
// reports the level it is driven at, and this file costs each.
using pickcell::command_level_from_string;
using pickcell::CommandLevel;
using pickcell::to_string;

/// The serial line and the controller's interpreter.
struct LinkSettings {
  double baud = 9600.0;            ///< a VAL controller's serial port (not in the paper)
  int bits_per_byte = 10;          ///< 8N1: a start and a stop bit
  int identifier_bytes = 3;        ///< a two-character identifier and the line end
  int value_bytes = 8;             ///< "+1234.5," in ASCII
  double interpret_s = 0.0264;     ///< the controller reads and dispatches a command
  double decode_value_s = 0.0212;  ///< the controller parses one number
  int dof = 4;                     ///< values in a full destination (the Adept One's four)
};

/// What a level sends for one pick and place.
struct CommandCount {
  int commands = 0;
  int values = 0;
};

CommandCount pick_place_commands(CommandLevel level, int dof);

/// The link time of `count`: bytes on the line plus interpretation.
double link_time_s(const LinkSettings& link, const CommandCount& count);

/// The link time of one pick and place at `level`.
double pick_place_link_time_s(const LinkSettings& link, CommandLevel level);

}  // namespace pickcell::food

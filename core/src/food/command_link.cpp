#include "pickcell/core/food/command_link.hpp"

#include <string>

#include "pickcell/core/errors.hpp"

namespace pickcell::food {

CommandCount pick_place_commands(CommandLevel level, int dof) {
  // Six motion segments (approach over the pick, down, up; approach over the
  // place, down, up) and the gripper's close and open.
  constexpr int kSegments = 8;
  switch (level) {
    case CommandLevel::kPrimitive:
      // The two approaches carry a full destination, the four vertical
      // segments their height alone.
      return {kSegments, 2 * dof + 4};
    case CommandLevel::kIntermediate:
      return {kSegments, dof};  // the pick destination, found on-line
    case CommandLevel::kOperational:
      return {1, dof};
  }
  return {};
}

double link_time_s(const LinkSettings& link, const CommandCount& count) {
  const double byte_s = link.bits_per_byte / link.baud;
  return count.commands * (link.identifier_bytes * byte_s + link.interpret_s) +
         count.values * (link.value_bytes * byte_s + link.decode_value_s);
}

double pick_place_link_time_s(const LinkSettings& link, CommandLevel level) {
  return link_time_s(link, pick_place_commands(level, link.dof));
}

}  // namespace pickcell::food

#include "pickcell/core/ports/command_level.hpp"

#include <string>

#include "pickcell/core/errors.hpp"

namespace pickcell {

std::string_view to_string(CommandLevel level) {
  switch (level) {
    case CommandLevel::kPrimitive:
      return "primitive";
    case CommandLevel::kIntermediate:
      return "intermediate";
    case CommandLevel::kOperational:
      return "operational";
  }
  return "unknown";
}

CommandLevel command_level_from_string(std::string_view text) {
  for (CommandLevel l :
       {CommandLevel::kPrimitive, CommandLevel::kIntermediate, CommandLevel::kOperational})
    if (text == to_string(l)) return l;
  throw InvalidInput("command level \"" + std::string(text) +
                         "\" is not one of primitive, intermediate, operational",
                     "/food/level");
}

}  // namespace pickcell

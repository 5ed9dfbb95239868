#include "cli/commands.h"

namespace lcagent::cli {

const std::vector<CommandEntry>& AllCommands() {
  static const std::vector<CommandEntry> commands = {
  };
  return commands;
}

}  // namespace lcagent::cli

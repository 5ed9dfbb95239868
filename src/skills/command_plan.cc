#include "skills/command_plan.h"

#include "core/error.h"
#include "planner/template_planner.h"

namespace lcagent::skills {

CommandPlan PlanCommand(const std::string& command, const PlannerOptions& options) {
  CommandPlan p;
  p.command = command;
  try {
    p.subgoals = MakePlanner(options)->Plan(command).subgoals;
  } catch (const Error& e) {
    throw Error("the " + options.backend + " planner refused '" + command + "': " + e.what());
  }
  try {
    p.task = UnderstandInstruction(command);
  } catch (const Error& e) {
    throw Error("cannot tell when '" + command + "' is solved: " + e.what());
  }
  return p;
}

}  // namespace lcagent::skills

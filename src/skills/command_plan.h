// A command made ready for the scheduler: the planner's sub-goals, and the task the env's success
// predicate reads (the template grammar's reading, whatever planner planned it). What `lcagent run`
// and the Python module's Skills.run both start from.
#pragma once

#include <string>
#include <vector>

#include "core/caption.h"
#include "core/task.h"
#include "planner/planner_registry.h"

namespace lcagent::skills {

struct CommandPlan {
  std::string command;
  Task task;
  std::vector<Caption> subgoals;
};

// Plans `command` with the planner `options` name; throws lcagent::Error naming which step refused
// it (the planner, or the reading of when it is solved) and why.
CommandPlan PlanCommand(const std::string& command, const PlannerOptions& options);

}  // namespace lcagent::skills

#include "planner/planner.h"

#include "core/error.h"
#include "core/text.h"

namespace lcagent {

void CheckInstruction(std::string_view instruction) {
  if (Trim(instruction).empty()) {
    throw Error("planner: the instruction is empty; give a task such as "
                "'Stack the red object on the blue object'");
  }
}

std::string SubgoalLines(const std::vector<Caption>& subgoals) {
  std::string out;
  for (const Caption& c : subgoals) out += CaptionText(c) + "\n";
  return out;
}

}  // namespace lcagent

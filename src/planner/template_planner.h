// The template planner: the embedded default backend. It understands the stacking grammar and its
// common paraphrases, produces the paper's decompositions, and refuses anything else clearly.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "core/task.h"
#include "planner/planner.h"

namespace lcagent {

// Parses an instruction in the stacking grammar, with paraphrases: "block"/"cube"/"one" for
// "object", "put"/"place"/"set"/"move" for "stack", "onto"/"on top of"/"atop" for "on",
// "pick up"/"grab"/"hold"/"take" for "grasp", "and then"/", then"/"; then"/"and" between steps,
// "pick up the X block and put it on the Y block", "build a tower of all three blocks", and a
// leading "please"/"can you"; and every exact text form of core's task-kind table (ParseTask).
// Validates the task (core's ValidateTask). Throws lcagent::Error
// naming the problem (unknown colour, object on itself, contradictory orders, unknown words).
Task UnderstandInstruction(std::string_view instruction);

// Backend "template": UnderstandInstruction + DecomposeTask (core/task.h: the paper's
// decompositions, one per row of the task-kind table); model "builtin".
class TemplatePlanner : public Planner {
 public:
  // Plans with the grammar above; raw_text is the list as FormatPlanText writes it.
  PlanResult Plan(const std::string& instruction) override;
  // "template".
  std::string Backend() const override { return "template"; }
  // "builtin".
  std::string Model() const override { return "builtin"; }
};

}  // namespace lcagent

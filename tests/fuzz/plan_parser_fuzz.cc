// Fuzz target: a planner backend's output (T5's or an HTTP server's text) through ParsePlanText
// (planner/plan_parser.h), which never throws. Every item is mapped or carries its problem, and
// the mapped sub-goals, written as the template backend writes a plan, parse back to themselves.
#include <cstdint>

#include "fuzz_common.h"
#include "planner/plan_parser.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace lcagent;
  const ParsedPlan plan = ParsePlanText(fuzz::Text(data, size));
  for (const PlanItem& item : plan.items) {
    fuzz::Check(item.caption.has_value() == item.problem.empty(), "an item is mapped or says why not");
  }
  const std::vector<Caption> subgoals = plan.Subgoals();
  fuzz::Check(subgoals.size() + plan.Unmapped().size() == plan.items.size(), "no item is lost");
  if (!subgoals.empty()) {
    fuzz::Check(ParsePlanText(FormatPlanText(subgoals)).Subgoals() == subgoals, "a formatted plan parses back to itself");
  }
  return 0;
}

// Parser of LLM output: turns a list of sub-goals in whatever shape a model writes it (numbered,
// bulleted, comma-, bracket- or quote-separated, one line or many, odd case and punctuation)
// into captions, and reports every item it cannot map instead of dropping it.
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "core/caption.h"

namespace lcagent {

// One item of the model's list.
struct PlanItem {
  std::string text;                // the item's words as written (original case), space-joined
  std::optional<Caption> caption;  // the caption it maps onto; nullopt when unmapped
  std::string problem;             // why it is unmapped (empty when mapped)
};

// The whole parse, in output order.
struct ParsedPlan {
  std::vector<PlanItem> items;       // mapped and unmapped items, in order
  std::vector<std::string> headers;  // label segments that end with ':' ("Sub-goals:", "Step 1:")

  // The mapped captions in order.
  std::vector<Caption> Subgoals() const;
  // The texts of the unmapped items, each with its problem ("text (problem)").
  std::vector<std::string> Unmapped() const;
};

// Parses a model's sub-goal list. Never throws; unknown text lands in unmapped items.
ParsedPlan ParsePlanText(std::string_view text);

// Words that carry no content in a list ("and", "then", "first", list numbers, single letters):
// a segment made only of them is not an item. Exposed so tests can check that nothing else is lost.
bool IsPlanFillerWord(std::string_view lower_word);

// The list form the template backend writes and the prompt's examples use:
// "The robot is grasping the red object, The red object is on top of the blue object."
std::string FormatPlanText(const std::vector<Caption>& subgoals);

}  // namespace lcagent

// The planner interface: a task instruction in, an ordered list of sub-goal captions out
// (the LLM of the paper, section 4 "Reasoning through Language with LLMs").
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "core/caption.h"

namespace lcagent {

// What a planner returns for one instruction.
struct PlanResult {
  std::vector<Caption> subgoals;      // ordered sub-goals, in the VLM's caption wording
  std::string raw_text;               // the backend's text exactly as produced, kept for logs
  std::vector<std::string> unmapped;  // output items that map onto no caption (reported, never dropped)
  std::string backend;                // registry name of the backend that produced it
  std::string model;                  // model identity (see Planner::Model)
};

// A planning backend. Plan() may be called repeatedly; one thread at a time per instance.
class Planner {
 public:
  virtual ~Planner() = default;

  // Decomposes `instruction` into sub-goals; throws lcagent::Error when it cannot.
  virtual PlanResult Plan(const std::string& instruction) = 0;

  // Registry name of the backend ("template", "t5", "http").
  virtual std::string Backend() const = 0;

  // Identity of the model behind the backend, part of the plan cache key ("builtin", a model
  // directory, "<api model>@<url>").
  virtual std::string Model() const = 0;
};

// Throws lcagent::Error when an instruction is empty or blank (every backend calls it first).
void CheckInstruction(std::string_view instruction);

// The sub-goals as one JSON-free text block, one caption a line ("The robot is grasping ...").
std::string SubgoalLines(const std::vector<Caption>& subgoals);

}  // namespace lcagent

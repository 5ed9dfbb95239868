// Tasks as values, in the paper's text forms.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "core/caption.h"
#include "core/color.h"

namespace lcagent {

// Which family a task belongs to; each kind has a row in core/task_kind.h and env/kind_table.h.
enum class TaskKind {
  kGrasp,        // "Grasp the X object"
  kStack,        // "Stack the X object on the Y object"
  kTripleStack,  // "Stack all three objects" (any order)
  kSequence,     // "Stack the X object on the Y object and then the Z object on the W object"
};

// One "X on Y" placement of a stacking task.
struct StackStep {
  Color object;
  Color support;
  bool operator==(const StackStep& o) const { return object == o.object && support == o.support; }
};

// A task. kGrasp uses `grasp`; kStack has one step; kSequence has two or more ordered steps;
// kTripleStack has none (any tower of all three counts).
struct Task {
  TaskKind kind = TaskKind::kGrasp;
  Color grasp = Color::kRed;
  std::vector<StackStep> steps;

  bool operator==(const Task& o) const {
    return kind == o.kind && (kind != TaskKind::kGrasp || grasp == o.grasp) && steps == o.steps;
  }
};

// "Grasp the X object".
Task GraspTask(Color object);

// "Stack the X object on the Y object"; throws when X == Y.
Task StackTask(Color object, Color support);

// "Stack all three objects".
Task TripleStackTask();

// An ordered composition; validates it (see ValidateTask) and throws lcagent::Error if invalid.
Task SequenceTask(std::vector<StackStep> steps);

// Throws lcagent::Error when a task cannot be carried out: an object on itself, or a later step
// that moves an object already placed or used as a support, or stacks on a covered object.
void ValidateTask(const Task& task);

// The paper's text form, e.g. "Stack the red object on the blue object".
std::string TaskText(const Task& task);

// Parses the paper's text forms (case-insensitive, whitespace-tolerant, optional final period,
// "on" or "on top of"). Throws lcagent::Error naming what is wrong and listing the accepted forms.
Task ParseTask(std::string_view text);

// The captions that are true once the task is solved (the goal state), in task order.
std::vector<Caption> GoalCaptions(const Task& task);

// The paper's decomposition of a task into sub-goal captions (the template planner's plan):
//   grasp X            -> [grasping X]
//   stack X on Y       -> [grasping X, X on top of Y]
//   compositions       -> the concatenation of each step's decomposition, in order
//   stack all three    -> the canonical tower blue (bottom), red, green (top):
//                         [grasping red, red on blue, grasping green, green on red]
//                         (the same as "Stack the red object on the blue object and then the
//                         green object on the red object", the paper's composition example)
// Validates the task first (ValidateTask).
std::vector<Caption> DecomposeTask(const Task& task);

}  // namespace lcagent

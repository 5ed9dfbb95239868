#include "core/task_kind.h"

#include <algorithm>

#include "core/error.h"
#include "core/vocabulary.h"

namespace lcagent {
namespace {

// ---- shared phrases of the paper's forms ----

// "the <colour> object"
Color ReadObject(WordCursor& w) {
  w.Expect("the");
  if (w.Done()) w.Fail("expected a colour at the end");
  const std::optional<Color> c = ColorWord(w.Current());
  if (!c) w.Fail("unknown colour '" + w.Current() + "' (the objects are red, green and blue)");
  w.Accept(w.Current());
  w.Expect("object");
  return *c;
}

// "on" or "on top of"
void ReadOn(WordCursor& w) {
  w.Expect("on");
  if (w.Accept("top")) w.Expect("of");
}

void ExpectEnd(WordCursor& w) {
  if (!w.Done()) w.Fail("unexpected words " + w.Where());
}

std::vector<Caption> StepCaptions(const Task& task, bool with_grasp) {
  std::vector<Caption> out;
  for (const StackStep& s : task.steps) {
    if (with_grasp) out.push_back(GraspingCaption(s.object));
    out.push_back(OnTopCaption(s.object, s.support));
  }
  return out;
}

// ---- grasp: "Grasp the X object" ----

Task ParseGrasp(WordCursor& w) {
  const Color c = ReadObject(w);
  ExpectEnd(w);
  return GraspTask(c);
}
std::string GraspText(const Task& t) { return "Grasp " + ObjectPhrase(t.grasp); }
std::vector<Caption> GraspCaptions(const Task& t) { return {GraspingCaption(t.grasp)}; }

// ---- stack and sequence: "Stack the X object on the Y object [and then the Z object on ...]" ----

Task ParseSteps(WordCursor& w) {
  std::vector<StackStep> steps;
  do {
    const Color x = ReadObject(w);
    ReadOn(w);
    const Color y = ReadObject(w);
    steps.push_back({x, y});
    if (w.Done()) break;
    w.Expect("and");
    w.Expect("then");
  } while (true);
  try {
    return SequenceTask(std::move(steps));
  } catch (const Error& e) {
    w.Fail(e.what());
  }
}
std::string StepsText(const Task& t) {
  std::string out = "Stack";
  for (size_t k = 0; k < t.steps.size(); ++k) {
    if (k) out += " and then";
    out += " " + ObjectPhrase(t.steps[k].object) + " on " + ObjectPhrase(t.steps[k].support);
  }
  return out;
}
std::vector<Caption> StepsGoal(const Task& t) { return StepCaptions(t, false); }
// Each step is [grasping X, X on top of Y]; a composition concatenates its steps.
std::vector<Caption> StepsDecomposition(const Task& t) {
  ValidateTask(t);
  return StepCaptions(t, true);
}

// ---- triple stack: "Stack all three objects" (any tower) ----

Task ParseTripleStack(WordCursor& w) {
  w.Expect("three");
  w.Expect("objects");
  ExpectEnd(w);
  return TripleStackTask();
}
std::string TripleStackText(const Task&) { return "Stack all three objects"; }
std::vector<Caption> NoGoalCaptions(const Task&) { return {}; }  // any tower: no single caption set
// The canonical tower blue (bottom), red, green (top): the paper's composition example.
std::vector<Caption> TripleStackDecomposition(const Task&) {
  return StepsDecomposition(SequenceTask({{Color::kRed, Color::kBlue}, {Color::kGreen, Color::kRed}}));
}

}  // namespace

const std::vector<TaskKindSpec>& TaskKinds() {
  static const std::vector<TaskKindSpec> rows = {
      {TaskKind::kGrasp, "grasp", "Grasp the X object", {"grasp"}, ParseGrasp, GraspText, GraspCaptions,
       GraspCaptions},
      {TaskKind::kStack, "stack", "Stack the X object on the Y object", {"stack"}, ParseSteps, StepsText,
       StepsGoal, StepsDecomposition},
      {TaskKind::kTripleStack, "triple stack", "Stack all three objects", {"stack", "all"}, ParseTripleStack,
       TripleStackText, NoGoalCaptions, TripleStackDecomposition},
      // Shares the stack row's head and parser: one step reads as a stack, more as a sequence.
      {TaskKind::kSequence, "sequence", "Stack the X object on the Y object and then the Z object on the W object",
       {"stack"}, ParseSteps, StepsText, StepsGoal, StepsDecomposition},
  };
  return rows;
}

const TaskKindSpec& TaskKindOf(TaskKind kind) {
  for (const TaskKindSpec& row : TaskKinds()) {
    if (row.kind == kind) return row;
  }
  throw Error("task kind " + std::to_string(static_cast<int>(kind)) + " has no row in the task-kind table");
}

const TaskKindSpec& TaskKindForWords(const WordCursor& words) {
  const TaskKindSpec* best = nullptr;
  std::vector<std::string_view> commands;
  for (const TaskKindSpec& row : TaskKinds()) {
    bool match = true;
    for (size_t k = 0; k < row.head.size() && match; ++k) match = words.Peek(row.head[k], k);
    if (match && (!best || row.head.size() > best->head.size())) best = &row;
    if (std::find(commands.begin(), commands.end(), row.head[0]) == commands.end()) commands.push_back(row.head[0]);
  }
  if (best) return *best;
  std::string names;
  for (size_t k = 0; k < commands.size(); ++k) {
    names += std::string(k == 0 ? "" : k + 1 == commands.size() ? " or " : ", ") + "'" + std::string(commands[k]) + "'";
  }
  words.Fail("expected " + names + " " + words.Where());
}

std::string AcceptedTaskForms() {
  std::string out = "accepted forms: ";
  const std::vector<TaskKindSpec>& rows = TaskKinds();
  for (size_t k = 0; k < rows.size(); ++k) {
    out += std::string(k == 0 ? "" : k + 1 == rows.size() ? ", and " : ", ") + "'" + rows[k].form + "'";
  }
  return out + " (X, Y, Z, W among red, green, blue)";
}

}  // namespace lcagent

#include "core/task.h"

#include <algorithm>

#include "core/error.h"
#include "core/task_kind.h"
#include "core/text.h"
#include "core/vocabulary.h"
#include "core/word_cursor.h"

namespace lcagent {

Task GraspTask(Color object) { return Task{TaskKind::kGrasp, object, {}}; }

Task StackTask(Color object, Color support) {
  Task t{TaskKind::kStack, Color::kRed, {{object, support}}};
  ValidateTask(t);
  return t;
}

Task TripleStackTask() { return Task{TaskKind::kTripleStack, Color::kRed, {}}; }

Task SequenceTask(std::vector<StackStep> steps) {
  Task t{steps.size() == 1 ? TaskKind::kStack : TaskKind::kSequence, Color::kRed, std::move(steps)};
  ValidateTask(t);
  return t;
}

void ValidateTask(const Task& task) {
  if ((task.kind == TaskKind::kStack && task.steps.size() != 1) ||
      (task.kind == TaskKind::kSequence && task.steps.size() < 2)) {
    throw Error("task: a stack has one step and a sequence at least two");
  }
  std::vector<Color> placed, covered;  // objects moved so far; objects with something on them
  for (size_t k = 0; k < task.steps.size(); ++k) {
    const StackStep& s = task.steps[k];
    const std::string step = "step " + std::to_string(k + 1) + " (" + ObjectPhrase(s.object) +
                             " on " + ObjectPhrase(s.support) + ")";
    if (s.object == s.support) throw Error("task: " + step + " stacks an object on itself");
    auto has = [](const std::vector<Color>& v, Color c) {
      return std::find(v.begin(), v.end(), c) != v.end();
    };
    if (has(placed, s.object)) {
      throw Error("task: " + step + " moves " + ObjectPhrase(s.object) +
                  " again, undoing an earlier step; the orders contradict each other");
    }
    if (has(covered, s.object)) {
      throw Error("task: " + step + " moves " + ObjectPhrase(s.object) +
                  ", which an earlier step covered; the orders contradict each other");
    }
    if (has(covered, s.support)) {
      throw Error("task: " + step + " puts it on " + ObjectPhrase(s.support) +
                  ", which an earlier step already covered; the orders contradict each other");
    }
    placed.push_back(s.object);
    covered.push_back(s.support);
  }
}

std::string TaskText(const Task& task) { return TaskKindOf(task.kind).text(task); }

Task ParseTask(std::string_view text) {
  const std::string prefix = "cannot parse task '" + std::string(text) + "': ";
  const std::string suffix = "; " + AcceptedTaskForms();
  std::string t = ToLower(Trim(text));
  if (t.empty()) throw Error(prefix + "the instruction is empty" + suffix);
  if (t.back() == '.') t.pop_back();
  std::vector<std::string> words;
  for (const std::string& w : SplitWords(t)) words.emplace_back(FoldWord(w, kTaskReader));
  WordCursor cursor(std::move(words), prefix, suffix);
  const TaskKindSpec& row = TaskKindForWords(cursor);
  for (std::string_view head : row.head) cursor.Expect(head);
  return row.parse(cursor);
}

std::vector<Caption> GoalCaptions(const Task& task) { return TaskKindOf(task.kind).goal_captions(task); }

std::vector<Caption> DecomposeTask(const Task& task) { return TaskKindOf(task.kind).decompose(task); }

}  // namespace lcagent

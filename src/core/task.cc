#include "core/task.h"

#include <algorithm>

#include "core/error.h"
#include "core/text.h"

namespace lcagent {
namespace {

constexpr const char* kAcceptedForms =
    "accepted forms: 'Grasp the X object', 'Stack the X object on the Y object', "
    "'Stack all three objects', and 'Stack the X object on the Y object and then the Z object "
    "on the W object' (X, Y, Z, W among red, green, blue)";

[[noreturn]] void Fail(std::string_view text, const std::string& why) {
  throw Error("cannot parse task '" + std::string(text) + "': " + why + "; " + kAcceptedForms);
}

// Cursor over the lower-cased words of a task text.
class Words {
 public:
  Words(std::vector<std::string> w, std::string_view text) : w_(std::move(w)), text_(text) {}
  bool Done() const { return i_ >= w_.size(); }
  bool Peek(std::string_view word) const { return !Done() && w_[i_] == word; }
  bool Accept(std::string_view word) {
    if (!Peek(word)) return false;
    ++i_;
    return true;
  }
  void Expect(std::string_view word) {
    if (!Accept(word)) {
      Fail(text_, "expected '" + std::string(word) + "' " + Where());
    }
  }
  // "the <colour> object"
  Color ObjectPhrase() {
    Expect("the");
    if (Done()) Fail(text_, "expected a colour at the end");
    const std::string& word = w_[i_];
    Color c;
    try {
      c = ParseColor(word);
    } catch (const Error&) {
      Fail(text_, "unknown colour '" + word + "' (the objects are red, green and blue)");
    }
    ++i_;
    Expect("object");
    return c;
  }
  // "on" or "on top of"
  void OnPhrase() {
    Expect("on");
    if (Accept("top")) Expect("of");
  }
  std::string Where() const {
    return Done() ? std::string("at the end") : "before '" + w_[i_] + "'";
  }

 private:
  std::vector<std::string> w_;
  std::string_view text_;
  size_t i_ = 0;
};

std::string ObjectText(Color c) { return "the " + std::string(ColorName(c)) + " object"; }

}  // namespace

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
    const std::string step = "step " + std::to_string(k + 1) + " (" + ObjectText(s.object) +
                             " on " + ObjectText(s.support) + ")";
    if (s.object == s.support) throw Error("task: " + step + " stacks an object on itself");
    auto has = [](const std::vector<Color>& v, Color c) {
      return std::find(v.begin(), v.end(), c) != v.end();
    };
    if (has(placed, s.object)) {
      throw Error("task: " + step + " moves " + ObjectText(s.object) +
                  " again, undoing an earlier step; the orders contradict each other");
    }
    if (has(covered, s.object)) {
      throw Error("task: " + step + " moves " + ObjectText(s.object) +
                  ", which an earlier step covered; the orders contradict each other");
    }
    if (has(covered, s.support)) {
      throw Error("task: " + step + " puts it on " + ObjectText(s.support) +
                  ", which an earlier step already covered; the orders contradict each other");
    }
    placed.push_back(s.object);
    covered.push_back(s.support);
  }
}

std::string TaskText(const Task& task) {
  switch (task.kind) {
    case TaskKind::kGrasp: return "Grasp " + ObjectText(task.grasp);
    case TaskKind::kTripleStack: return "Stack all three objects";
    case TaskKind::kStack:
    case TaskKind::kSequence: {
      std::string out = "Stack";
      for (size_t k = 0; k < task.steps.size(); ++k) {
        if (k) out += " and then";
        out += " " + ObjectText(task.steps[k].object) + " on " + ObjectText(task.steps[k].support);
      }
      return out;
    }
  }
  return "";
}

Task ParseTask(std::string_view text) {
  std::string t = ToLower(Trim(text));
  if (t.empty()) Fail(text, "the instruction is empty");
  if (t.back() == '.') t.pop_back();
  Words w(SplitWords(t), text);
  if (w.Accept("grasp")) {
    const Color c = w.ObjectPhrase();
    if (!w.Done()) Fail(text, "unexpected words " + w.Where());
    return GraspTask(c);
  }
  w.Expect("stack");
  if (w.Accept("all")) {
    w.Expect("three");
    w.Expect("objects");
    if (!w.Done()) Fail(text, "unexpected words " + w.Where());
    return TripleStackTask();
  }
  std::vector<StackStep> steps;
  do {
    const Color x = w.ObjectPhrase();
    w.OnPhrase();
    const Color y = w.ObjectPhrase();
    steps.push_back({x, y});
    if (w.Done()) break;
    w.Expect("and");
    w.Expect("then");
  } while (true);
  try {
    return SequenceTask(std::move(steps));
  } catch (const Error& e) {
    Fail(text, e.what());
  }
}

std::vector<Caption> GoalCaptions(const Task& task) {
  switch (task.kind) {
    case TaskKind::kGrasp: return {GraspingCaption(task.grasp)};
    case TaskKind::kTripleStack: return {};  // any tower: no single caption set
    case TaskKind::kStack:
    case TaskKind::kSequence: {
      std::vector<Caption> out;
      for (const StackStep& s : task.steps) out.push_back(OnTopCaption(s.object, s.support));
      return out;
    }
  }
  return {};
}

}  // namespace lcagent

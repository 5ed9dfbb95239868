#include "planner/template_planner.h"

#include <cctype>
#include <optional>

#include "core/error.h"
#include "core/text.h"
#include "planner/plan_parser.h"

namespace lcagent {
namespace {

constexpr const char* kUnderstands =
    "the template planner understands 'Grasp the red object' (also 'pick up', 'grab', 'hold'), "
    "'Stack the red object on the blue object' (also 'put'/'place' ... 'on'/'onto'/'on top of', "
    "'block'/'cube' for 'object'), 'Stack all three objects', and compositions of stacking steps "
    "joined by 'and then'; for free-form instructions use --planner t5 or --planner http";

// Colour words that are not objects of the scene: named as unknown colours, not unknown words.
bool IsOtherColourWord(const std::string& w) {
  static const char* kOther[] = {"yellow", "purple", "orange", "black", "white", "pink", "brown",
                                 "grey",   "gray",   "cyan",   "magenta", "violet", "gold", "silver"};
  for (const char* o : kOther) {
    if (w == o) return true;
  }
  return false;
}

// Folds the paraphrases onto the canonical words of the grammar.
std::string Canon(const std::string& w) {
  static const std::vector<std::pair<std::vector<const char*>, const char*>> kMap = {
      {{"object", "block", "cube", "box", "brick", "one", "piece"}, "object"},
      {{"objects", "blocks", "cubes", "boxes", "bricks", "ones", "pieces"}, "objects"},
      {{"stack", "put", "place", "set", "move", "lay", "position"}, "stack"},
      {{"grasp", "grab", "grip", "hold", "take", "lift", "pick", "seize"}, "grasp"},
      {{"on", "onto", "atop", "upon"}, "on"},
      {{"the", "a", "an"}, "the"},
      {{"build", "make", "form", "create"}, "build"},
  };
  for (const auto& [words, canon] : kMap) {
    for (const char* s : words) {
      if (w == s) return canon;
    }
  }
  return w;
}

// Lower-cased words with sentence punctuation turned into "," (a step separator).
std::vector<std::string> Tokens(std::string_view text) {
  std::vector<std::string> out;
  std::string cur;
  auto end = [&] {
    if (!cur.empty()) out.push_back(Canon(ToLower(cur)));
    cur.clear();
  };
  for (size_t i = 0; i < text.size(); ++i) {
    const unsigned char ch = static_cast<unsigned char>(text[i]);
    if (ch == 0xE2 && i + 2 < text.size() && (static_cast<unsigned char>(text[i + 1]) & 0xFE) == 0x80) {
      end();  // U+2000..U+207F: curly quotes, dashes, ellipsis: a word break
      i += 2;
    } else if (std::isalnum(ch) || ch >= 0x80 || ((ch == '\'' || ch == '-') && !cur.empty())) {
      cur.push_back(static_cast<char>(ch));
    } else if (ch == ',' || ch == ';' || ch == '.' || ch == '!' || ch == '?') {
      end();
      out.push_back(",");
    } else {
      end();
    }
  }
  end();
  while (!out.empty() && out.back() == ",") out.pop_back();  // final punctuation
  return out;
}

class Grammar {
 public:
  Grammar(std::string_view text) : text_(text), w_(Tokens(text)) {}

  Task Parse() {
    SkipPoliteness();
    if (Done()) Fail("it has no words");
    if (Accept("grasp")) {
      Accept("up");
      const Color x = Object(std::nullopt);
      if (Done()) return GraspTask(x);
      // "pick up the red block and put it on the blue block"
      if (Peek("and") || Peek(",")) {
        const size_t save = i_;
        while (Accept(",") || Accept("and") || Accept("then")) {
        }
        if (Accept("stack")) {
          std::vector<StackStep> steps;
          const Color y = (Expect("it"), On(), Object(x));
          steps.push_back({x, y});
          return Steps(std::move(steps));
        }
        i_ = save;
      }
      Fail("a grasp is a task of its own: nothing may follow 'grasp the " +
           std::string(ColorName(x)) + " object' (unexpected " + Where() + ")");
    }
    if (Accept("build")) {
      Accept("the");
      if (!(Accept("tower") || Accept("stack"))) Fail("expected 'build a tower of all three objects'");
      if (!(Accept("of") || Accept("with") || Accept("from"))) {
        if (!Done()) Fail("expected 'of' " + Where());
        return Finish(TripleStackTask());
      }
      AllThree(true);
      return Finish(TripleStackTask());
    }
    if (!Accept("stack")) {
      if (!Done() && w_[i_] != ",") {
        Fail("unknown command '" + w_[i_] + "' (commands: grasp, stack, put, place, pick up)");
      }
      Fail("expected a command such as 'stack' or 'grasp'");
    }
    Accept("up");
    if (AllThree(false)) {
      // optional "on top of each other" / "into a tower" / "in a tower"
      if (Accept("on")) {
        Accept("top");
        Expect("of");
        Expect("each");
        Expect("other");
      } else if (Accept("into") || Accept("in")) {
        Accept("the");
        Expect("tower");
      }
      return Finish(TripleStackTask());
    }
    std::vector<StackStep> steps;
    const Color x = Object(std::nullopt);
    On();
    const Color y = Object(x);
    steps.push_back({x, y});
    return Steps(std::move(steps));
  }

 private:
  // Continues a composition: separator, optional verb, "X on Y"; then validates.
  Task Steps(std::vector<StackStep> steps) {
    while (!Done()) {
      bool sep = false;
      while (Accept(",") || Accept("and") || Accept("then") || Accept("finally") ||
             (Peek("after") && (Accept("after"), Expect("that"), true))) {
        sep = true;
      }
      if (!sep) Fail("expected 'and then' between steps, not " + Where());
      if (Done()) break;
      if (Peek("grasp")) {
        Fail("compositions are sequences of stacking steps; a grasp cannot follow a stack");
      }
      Accept("stack");
      const Color x = Object(std::nullopt);
      On();
      const Color y = Object(x);
      steps.push_back({x, y});
    }
    try {
      return SequenceTask(std::move(steps));
    } catch (const Error& e) {
      Fail(e.what());
    }
  }

  // "all three objects", "all the objects", "all objects", "the three objects", "all three";
  // with `required`, failure is an error, otherwise it rewinds and returns false.
  bool AllThree(bool required) {
    const size_t save = i_;
    const bool all = Accept("all");
    Accept("the");
    const std::string count = Done() ? "" : w_[i_];
    const bool three = Accept("three") || Accept("3");
    if (!three && !Done() && (w_[i_] == "two" || w_[i_] == "four" || w_[i_] == "five" ||
                              w_[i_] == "2" || w_[i_] == "4" || w_[i_] == "5")) {
      Fail("there are three objects (red, green and blue), not " + w_[i_]);
    }
    const bool objects = Accept("objects");
    if ((all && (three || objects)) || (three && objects)) return true;
    if (required) Fail("expected 'all three objects' " + Where());
    i_ = save;
    return false;
  }

  // "on", "on top of", "onto", "on the top of".
  void On() {
    if (!Accept("on")) {
      if (Peek("under") || Peek("below") || Peek("beneath") || Peek("beside") || Peek("next") ||
          Peek("near") || Peek("behind")) {
        Fail("only stacking on top is supported, not '" + w_[i_] + "'");
      }
      Fail("expected 'on' " + Where());
    }
    const size_t save = i_;
    Accept("the");
    if (Accept("top")) {
      Expect("of");
    } else {
      i_ = save;
    }
  }

  // "[the] <colour> [object]"; "itself" names `self` (an error the task validation reports).
  Color Object(std::optional<Color> self) {
    if (self && (Accept("itself") || Accept("it"))) return *self;
    Accept("the");
    if (Done()) Fail("expected an object such as 'the red object' at the end");
    const std::string word = w_[i_];
    if (word == "red" || word == "green" || word == "blue") {
      ++i_;
      Accept("object");
      return ParseColor(word);
    }
    if (IsOtherColourWord(word) || (i_ + 1 < w_.size() && w_[i_ + 1] == "object")) {
      Fail("unknown colour '" + word + "' (the objects are red, green and blue)");
    }
    Fail("expected an object such as 'the red object' " + Where());
  }

  void SkipPoliteness() {
    static const char* kPolite[] = {"please", "can", "could", "would", "will", "you", "kindly",
                                    "robot", "now", ","};
    bool again = true;
    while (again && !Done()) {
      again = false;
      for (const char* p : kPolite) {
        if (w_[i_] == p) {
          ++i_;
          again = true;
          break;
        }
      }
    }
    while (!w_.empty() && (w_.back() == "please" || w_.back() == ",")) w_.pop_back();
  }

  Task Finish(Task t) {
    if (!Done()) Fail("unexpected words " + Where());
    return t;
  }

  bool Done() const { return i_ >= w_.size(); }
  bool Peek(const char* w) const { return !Done() && w_[i_] == w; }
  bool Accept(const char* w) {
    if (!Peek(w)) return false;
    ++i_;
    return true;
  }
  void Expect(const char* w) {
    if (!Accept(w)) Fail("expected '" + std::string(w) + "' " + Where());
  }
  std::string Where() const {
    return Done() ? std::string("at the end") : "before '" + w_[i_] + "'";
  }
  [[noreturn]] void Fail(const std::string& why) const {
    throw Error("template planner: cannot plan '" + std::string(text_) + "': " + why + "; " +
                kUnderstands);
  }

  std::string_view text_;
  std::vector<std::string> w_;
  size_t i_ = 0;
};

}  // namespace

Task UnderstandInstruction(std::string_view instruction) {
  CheckInstruction(instruction);
  return Grammar(instruction).Parse();
}

std::vector<Caption> DecomposeTask(const Task& task) {
  switch (task.kind) {
    case TaskKind::kGrasp: return {GraspingCaption(task.grasp)};
    case TaskKind::kTripleStack:
      return DecomposeTask(SequenceTask({{Color::kRed, Color::kBlue}, {Color::kGreen, Color::kRed}}));
    case TaskKind::kStack:
    case TaskKind::kSequence: {
      ValidateTask(task);
      std::vector<Caption> out;
      for (const StackStep& s : task.steps) {
        out.push_back(GraspingCaption(s.object));
        out.push_back(OnTopCaption(s.object, s.support));
      }
      return out;
    }
  }
  throw Error("DecomposeTask: unknown task kind");
}

PlanResult TemplatePlanner::Plan(const std::string& instruction) {
  PlanResult r;
  r.subgoals = DecomposeTask(UnderstandInstruction(instruction));
  r.raw_text = FormatPlanText(r.subgoals);
  r.backend = Backend();
  r.model = Model();
  return r;
}

}  // namespace lcagent

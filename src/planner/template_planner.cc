#include "planner/template_planner.h"

#include <cctype>
#include <optional>

#include "core/error.h"
#include "core/text.h"
#include "core/vocabulary.h"
#include "core/word_cursor.h"
#include "planner/plan_parser.h"

namespace lcagent {
namespace {

constexpr const char* kUnderstands =
    "the template planner understands 'Grasp the red object' (also 'pick up', 'grab', 'hold'), "
    "'Stack the red object on the blue object' (also 'put'/'place' ... 'on'/'onto'/'on top of', "
    "'block'/'cube' for 'object'), 'Stack all three objects', and compositions of stacking steps "
    "joined by 'and then'; for free-form instructions use --planner t5 or --planner http";

// Lower-cased words with sentence punctuation turned into "," (a step separator).
std::vector<std::string> Tokens(std::string_view text) {
  std::vector<std::string> out;
  std::string cur;
  auto end = [&] {
    if (!cur.empty()) out.emplace_back(FoldWord(ToLower(cur), kInstructionReader));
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
  // Final punctuation and a trailing "please" say nothing.
  while (!out.empty() && (out.back() == "," || out.back() == "please")) out.pop_back();
  return out;
}

class Grammar : WordCursor {
 public:
  Grammar(std::string_view text)
      : WordCursor(Tokens(text), "template planner: cannot plan '" + std::string(text) + "': ",
                   std::string("; ") + kUnderstands) {}

  Task Parse() {
    SkipPoliteness();
    if (Done()) Fail("it has no words");
    if (Accept("grasp")) {
      Accept("up");
      const Color x = Object(std::nullopt);
      if (Done()) return GraspTask(x);
      // "pick up the red block and put it on the blue block"
      if (Peek("and") || Peek(",")) {
        const size_t save = Position();
        while (Accept(",") || Accept("and") || Accept("then")) {
        }
        if (Accept("stack")) {
          std::vector<StackStep> steps;
          const Color y = (Expect("it"), On(), Object(x));
          steps.push_back({x, y});
          return Steps(std::move(steps));
        }
        Rewind(save);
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
      if (!Done() && Current() != ",") {
        Fail("unknown command '" + Current() + "' (commands: grasp, stack, put, place, pick up)");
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
    const size_t save = Position();
    const bool all = Accept("all");
    Accept("the");
    const bool three = Accept("three") || Accept("3");
    if (!three && !Done() && HasWordRole(Current(), WordRole::kWrongCount)) {
      Fail("there are three objects (red, green and blue), not " + Current());
    }
    const bool objects = Accept("objects");
    if ((all && (three || objects)) || (three && objects)) return true;
    if (required) Fail("expected 'all three objects' " + Where());
    Rewind(save);
    return false;
  }

  // "on", "on top of", "onto", "on the top of".
  void On() {
    if (!Accept("on")) {
      if (!Done() && HasWordRole(Current(), WordRole::kOtherRelation)) {
        Fail("only stacking on top is supported, not '" + Current() + "'");
      }
      Fail("expected 'on' " + Where());
    }
    const size_t save = Position();
    Accept("the");
    if (Accept("top")) {
      Expect("of");
    } else {
      Rewind(save);
    }
  }

  // "[the] <colour> [object]"; "itself" names `self` (an error the task validation reports).
  Color Object(std::optional<Color> self) {
    if (self && (Accept("itself") || Accept("it"))) return *self;
    Accept("the");
    if (Done()) Fail("expected an object such as 'the red object' at the end");
    const std::string word = Current();
    if (const std::optional<Color> c = ColorWord(word)) {
      Accept(word);
      Accept("object");
      return *c;
    }
    if (HasWordRole(word, WordRole::kOtherColour) || Peek("object", 1)) {
      Fail("unknown colour '" + word + "' (the objects are red, green and blue)");
    }
    Fail("expected an object such as 'the red object' " + Where());
  }

  void SkipPoliteness() {
    while (!Done() && HasWordRole(Current(), WordRole::kPolite)) Accept(Current());
  }

  Task Finish(Task t) {
    if (!Done()) Fail("unexpected words " + Where());
    return t;
  }
};

}  // namespace

Task UnderstandInstruction(std::string_view instruction) {
  CheckInstruction(instruction);
  try {
    return Grammar(instruction).Parse();
  } catch (const Error&) {
    // A kind of the task-kind table that the paraphrase grammar does not know yet still plans in
    // its exact text form; otherwise the grammar's error, which names what it understands.
    try {
      return ParseTask(instruction);
    } catch (const Error&) {
    }
    throw;
  }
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

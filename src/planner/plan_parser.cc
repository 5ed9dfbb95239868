#include "planner/plan_parser.h"

#include <algorithm>
#include <cctype>

#include "core/text.h"
#include "core/vocabulary.h"

namespace lcagent {
namespace {

// A word of the model's text: as written, and reduced to a canonical token for matching.
struct Word {
  std::string orig;   // original spelling
  std::string lower;  // ASCII lower case
  std::string norm;   // canonical token (core/vocabulary.h: "cube" -> "object", "onto" -> "on")
};

// A run of words between two breaks (newline, list punctuation, brackets, quotes).
struct Segment {
  std::vector<Word> words;
  bool ends_with_colon = false;
};

bool IsAlnum(unsigned char ch) { return std::isalnum(ch) != 0; }

bool IsNegation(const std::string& lower) {
  return HasWordRole(lower, WordRole::kNegation) ||
         (lower.size() > 3 && lower.compare(lower.size() - 3, 3, "n't") == 0);
}

// Splits text into segments. Breaks: newlines, ASCII punctuation other than a hyphen or
// apostrophe inside a word, and the Unicode punctuation blocks (bullets, curly quotes, dashes).
std::vector<Segment> Segments(std::string_view text) {
  std::vector<Segment> segs(1);
  std::string cur;
  auto end_word = [&] {
    if (cur.empty()) return;
    Word w;
    w.orig = cur;
    w.lower = ToLower(cur);
    w.norm = FoldWord(w.lower, kPlanReader);
    segs.back().words.push_back(std::move(w));
    cur.clear();
  };
  auto brk = [&](bool colon) {
    end_word();
    if (!segs.back().words.empty()) {
      segs.back().ends_with_colon = colon;
      segs.emplace_back();
    }
  };
  const size_t n = text.size();
  for (size_t i = 0; i < n; ++i) {
    const unsigned char ch = static_cast<unsigned char>(text[i]);
    if (IsAlnum(ch)) {
      cur.push_back(static_cast<char>(ch));
    } else if ((ch == '\'' || ch == '-') && !cur.empty() && i + 1 < n &&
               IsAlnum(static_cast<unsigned char>(text[i + 1]))) {
      cur.push_back(static_cast<char>(ch));  // "isn't", "sub-goal"
    } else if (ch == ' ' || ch == '\t') {
      end_word();
    } else if (ch >= 0x80) {
      // U+2000..U+207F (E2 80..81 xx) and U+0080..U+00BF (C2 xx) are punctuation: break.
      if (ch == 0xE2 && i + 2 < n && (static_cast<unsigned char>(text[i + 1]) == 0x80 ||
                                      static_cast<unsigned char>(text[i + 1]) == 0x81)) {
        brk(false);
        i += 2;
      } else if (ch == 0xC2 && i + 1 < n) {
        brk(false);
        i += 1;
      } else {
        cur.push_back(static_cast<char>(ch));  // letters of other scripts stay in the word
      }
    } else {
      brk(ch == ':');
    }
  }
  brk(false);
  segs.pop_back();  // always empty after the final break
  return segs;
}

// Cursor for the caption patterns over one segment.
class Matcher {
 public:
  explicit Matcher(const std::vector<Word>& w) : w_(w) {}

  // Tries both patterns at word `start`; on success returns the caption and sets *end.
  // `last_object` resolves "it" ("... and put it on the blue object").
  std::optional<Caption> Match(size_t start, std::optional<Color> last_object, size_t* end,
                               std::string* problem) {
    if (auto c = Grasping(start, end)) return c;
    return OnTop(start, last_object, end, problem);
  }

 private:
  bool Is(size_t i, const char* norm) const { return i < w_.size() && w_[i].norm == norm; }
  void Opt(size_t* i, const char* norm) const {
    if (Is(*i, norm)) ++*i;
  }
  void OptCopula(size_t* i) const {
    for (int k = 0; k < 2; ++k) Opt(i, "is");
  }
  std::optional<Color> ColorAt(size_t* i) const {
    if (*i >= w_.size()) return std::nullopt;
    const std::optional<Color> c = ColorWord(w_[*i].norm);
    if (c) ++*i;
    return c;
  }

  // [the] robot [is] grasp [up] [the] C [object]   |   grasp [up] [the] C [object]
  // (the words as folded: "grasping", "holds", "picked" read "grasp")
  std::optional<Caption> Grasping(size_t i, size_t* end) const {
    Opt(&i, "the");
    if (Is(i, "robot")) {
      ++i;
      OptCopula(&i);
    }
    if (!Is(i, "grasp")) return std::nullopt;
    ++i;
    Opt(&i, "up");
    Opt(&i, "the");
    const std::optional<Color> c = ColorAt(&i);
    if (!c) return std::nullopt;
    Opt(&i, "object");
    *end = i;
    return GraspingCaption(*c);
  }

  // [stack] [the] C [object] [is] [stack] on [the] [top] [of] [the] C' [object]
  std::optional<Caption> OnTop(size_t i, std::optional<Color> last_object, size_t* end,
                               std::string* problem) const {
    Opt(&i, "stack");
    Opt(&i, "the");
    std::optional<Color> x = ColorAt(&i);
    if (!x && last_object && i < w_.size() && w_[i].lower == "it") {
      x = last_object;
      ++i;
    }
    if (!x) return std::nullopt;
    Opt(&i, "object");
    OptCopula(&i);
    Opt(&i, "stack");
    if (!Is(i, "on")) return std::nullopt;
    ++i;
    Opt(&i, "the");
    Opt(&i, "top");
    Opt(&i, "of");
    Opt(&i, "the");
    const std::optional<Color> y = ColorAt(&i);
    if (!y) return std::nullopt;
    Opt(&i, "object");
    *end = i;
    if (*x == *y) {
      *problem = "an object cannot be on top of itself";
      return std::nullopt;
    }
    return OnTopCaption(*x, *y);
  }

  const std::vector<Word>& w_;
};

std::string JoinOrig(const std::vector<Word>& w, size_t b, size_t e) {
  std::string out;
  for (size_t i = b; i < e; ++i) {
    if (i > b) out += ' ';
    out += w[i].orig;
  }
  return out;
}

}  // namespace

bool IsPlanFillerWord(std::string_view lower_word) {
  if (lower_word.empty()) return true;
  if (lower_word.size() == 1 && std::isalpha(static_cast<unsigned char>(lower_word[0]))) return true;
  if (std::all_of(lower_word.begin(), lower_word.end(),
                  [](char c) { return std::isdigit(static_cast<unsigned char>(c)) != 0; })) {
    return true;
  }
  return HasWordRole(lower_word, WordRole::kListFiller);
}

std::vector<Caption> ParsedPlan::Subgoals() const {
  std::vector<Caption> out;
  for (const PlanItem& it : items) {
    if (it.caption) out.push_back(*it.caption);
  }
  return out;
}

std::vector<std::string> ParsedPlan::Unmapped() const {
  std::vector<std::string> out;
  for (const PlanItem& it : items) {
    if (!it.caption) out.push_back(it.text + " (" + it.problem + ")");
  }
  return out;
}

ParsedPlan ParsePlanText(std::string_view text) {
  ParsedPlan plan;
  std::optional<Color> last_object;
  for (const Segment& seg : Segments(text)) {
    const std::vector<Word>& w = seg.words;
    const bool negated =
        std::any_of(w.begin(), w.end(), [](const Word& x) { return IsNegation(x.lower); });
    std::vector<PlanItem> found;
    size_t pending_begin = 0;  // start of words not yet assigned to an item
    auto flush = [&](size_t end, std::string problem) {
      bool content = false;
      for (size_t k = pending_begin; k < end; ++k) content |= !IsPlanFillerWord(w[k].lower);
      if (content) found.push_back({JoinOrig(w, pending_begin, end), std::nullopt, std::move(problem)});
    };
    if (negated) {
      flush(w.size(), "negated: a sub-goal must state what should become true");
    } else {
      Matcher m(w);
      std::string problem;
      size_t i = 0;
      while (i < w.size()) {
        size_t end = i;
        std::string p;
        std::optional<Caption> c = m.Match(i, last_object, &end, &p);
        if (c) {
          flush(i, problem.empty() ? "no caption matches" : problem);
          problem.clear();
          found.push_back({JoinOrig(w, i, end), c, ""});
          last_object = c->object;
          pending_begin = i = end;
        } else {
          if (!p.empty()) problem = p;
          ++i;
        }
      }
      flush(w.size(), problem.empty() ? "no caption matches" : problem);
    }
    const bool any_caption =
        std::any_of(found.begin(), found.end(), [](const PlanItem& it) { return it.caption.has_value(); });
    if (seg.ends_with_colon && !any_caption) {
      plan.headers.push_back(JoinOrig(w, 0, w.size()));
      continue;
    }
    for (PlanItem& it : found) plan.items.push_back(std::move(it));
  }
  return plan;
}

std::string FormatPlanText(const std::vector<Caption>& subgoals) {
  std::string out;
  for (size_t i = 0; i < subgoals.size(); ++i) {
    if (i) out += ", ";
    out += CaptionText(subgoals[i]);
  }
  if (!out.empty()) out += ".";
  return out;
}

}  // namespace lcagent

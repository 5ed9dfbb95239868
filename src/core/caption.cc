#include "core/caption.h"

#include "core/error.h"
#include "core/text.h"

namespace lcagent {
namespace {

constexpr bool RowsInEnumOrder() {
  for (size_t k = 0; k < kCaptionKinds.size(); ++k) {
    if (static_cast<size_t>(kCaptionKinds[k].kind) != k) return false;
  }
  return true;
}
static_assert(RowsInEnumOrder(), "kCaptionKinds rows must be in CaptionKind order");

constexpr bool AritiesFitCaption() {
  for (const CaptionKindSpec& spec : kCaptionKinds) {
    if (spec.arity < 1 || spec.arity > 2) return false;
  }
  return true;
}
static_assert(AritiesFitCaption(), "a Caption names one or two objects");

// The colours a caption names, in its wording's placeholder order.
std::array<Color, 2> Arguments(const Caption& c) { return {c.object, c.support}; }

Caption Make(CaptionKind kind, const std::array<Color, 2>& args) {
  return Caption{kind, args[0], CaptionKindOf(kind).arity < 2 ? args[0] : args[1]};
}

// A kind's wording with "{0}" and "{1}" replaced by `names`.
std::string Fill(const CaptionKindSpec& spec, const std::array<std::string_view, 2>& names) {
  std::string out;
  for (const char* p = spec.wording; *p; ++p) {
    if (p[0] == '{' && p[1] && p[2] == '}') {
      out += names[p[1] - '0'];
      p += 2;
    } else {
      out += *p;
    }
  }
  return out;
}

}  // namespace

Caption GraspingCaption(Color object) { return Caption{CaptionKind::kGrasping, object, object}; }

Caption OnTopCaption(Color object, Color support) {
  if (object == support) {
    throw Error("caption: the " + std::string(ColorName(object)) +
                " object cannot be on top of itself; name two different colours");
  }
  return Caption{CaptionKind::kOnTop, object, support};
}

const std::array<Caption, kNumCaptions>& AllCaptions() {
  static const std::array<Caption, kNumCaptions> all = [] {
    std::array<Caption, kNumCaptions> a{};
    int i = 0;
    for (const CaptionKindSpec& spec : kCaptionKinds) {
      // Ordered choices of `arity` distinct colours, in colour order (the first varies slowest).
      for (Color x : kAllColors) {
        if (spec.arity == 1) {
          a[i++] = Make(spec.kind, {x, x});
          continue;
        }
        for (Color y : kAllColors)
          if (x != y) a[i++] = Make(spec.kind, {x, y});
      }
    }
    return a;
  }();
  return all;
}

int CaptionIndex(const Caption& c) {
  const int arity = CaptionKindOf(c.kind).arity;
  const std::array<Color, 2> args = Arguments(c);
  // Rank of the ordered colour choice: each colour counts the unused colours below it.
  int rank = 0;
  for (int p = 0; p < arity; ++p) {
    int below = ColorIndex(args[p]);
    for (int q = 0; q < p; ++q) below -= ColorIndex(args[q]) < ColorIndex(args[p]);
    rank = rank * (kNumColors - p) + below;
  }
  return FirstCaptionOf(c.kind) + rank;
}

std::string CaptionText(const Caption& c) {
  return Fill(CaptionKindOf(c.kind), {ColorName(c.object), ColorName(c.support)});
}

std::optional<Caption> TryParseCaption(std::string_view text) {
  std::string t = ToLower(Trim(text));
  if (!t.empty() && t.back() == '.') t.pop_back();
  const std::string norm = Join(SplitWords(t), " ");
  for (const Caption& c : AllCaptions()) {
    if (norm == ToLower(CaptionText(c))) return c;
  }
  return std::nullopt;
}

Caption ParseCaption(std::string_view text) {
  if (auto c = TryParseCaption(text)) return *c;
  std::string forms;
  for (const CaptionKindSpec& spec : kCaptionKinds) {
    forms += std::string(forms.empty() ? "'" : " or '") + Fill(spec, {"X", "Y"}) + "'";
  }
  throw Error("not a caption: '" + std::string(text) + "'; captions read " + forms +
              " with X, Y among red, green, blue");
}

std::vector<std::string> CaptionTexts(const std::vector<Caption>& captions) {
  std::vector<std::string> out;
  for (const Caption& c : captions) out.push_back(CaptionText(c));
  return out;
}

std::vector<std::string> AllCaptionTexts() { return CaptionTexts({AllCaptions().begin(), AllCaptions().end()}); }

}  // namespace lcagent

#include "core/caption.h"

#include "core/error.h"
#include "core/text.h"

namespace lcagent {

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
    for (Color c : kAllColors) a[i++] = GraspingCaption(c);
    for (Color x : kAllColors)
      for (Color y : kAllColors)
        if (x != y) a[i++] = OnTopCaption(x, y);
    return a;
  }();
  return all;
}

int CaptionIndex(const Caption& c) {
  if (c.kind == CaptionKind::kGrasping) return ColorIndex(c.object);
  const int x = ColorIndex(c.object), y = ColorIndex(c.support);
  return 3 + 2 * x + (y > x ? y - 1 : y);
}

std::string CaptionText(const Caption& c) {
  if (c.kind == CaptionKind::kGrasping) {
    return "The robot is grasping the " + std::string(ColorName(c.object)) + " object";
  }
  return "The " + std::string(ColorName(c.object)) + " object is on top of the " +
         std::string(ColorName(c.support)) + " object";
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
  throw Error("not a caption: '" + std::string(text) +
              "'; captions read 'The robot is grasping the X object' or "
              "'The X object is on top of the Y object' with X, Y among red, green, blue");
}

}  // namespace lcagent

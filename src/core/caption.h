// Captions: the paper's 9 sub-goal sentences that the annotator, the VLM and the planner share.
#pragma once

#include <array>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "core/caption_kind.h"
#include "core/color.h"

namespace lcagent {

// One caption: "The robot is grasping the <object> object" or
// "The <object> object is on top of the <support> object".
struct Caption {
  CaptionKind kind = CaptionKind::kGrasping;
  Color object = Color::kRed;   // grasped object, or the upper object
  Color support = Color::kRed;  // lower object (kinds of arity 2 only; equals object for kGrasping)

  bool operator==(const Caption& o) const {
    return kind == o.kind && object == o.object && (CaptionKindOf(kind).arity < 2 || support == o.support);
  }
  bool operator!=(const Caption& o) const { return !(*this == o); }
};

// Builds "The robot is grasping the X object".
Caption GraspingCaption(Color object);

// Builds "The X object is on top of the Y object"; throws lcagent::Error when X == Y.
Caption OnTopCaption(Color object, Color support);

// The caption vocabulary in a fixed order: kinds in kCaptionKinds order, each kind's captions over
// its ordered colour choices in colour order (index table):
//   0 grasping red, 1 grasping green, 2 grasping blue,
//   3 red on green, 4 red on blue, 5 green on red, 6 green on blue, 7 blue on red, 8 blue on green.
const std::array<Caption, kNumCaptions>& AllCaptions();

// Index of a caption in AllCaptions().
int CaptionIndex(const Caption& c);

// The paper's exact wording, e.g. "The red object is on top of the blue object".
std::string CaptionText(const Caption& c);

// CaptionText of each caption, in order.
std::vector<std::string> CaptionTexts(const std::vector<Caption>& captions);

// CaptionText of every caption, in AllCaptions() order (the VLM's vocabulary and label columns).
std::vector<std::string> AllCaptionTexts();

// Parses the exact paper wording (case-insensitive, whitespace-tolerant, optional final period);
// returns nullopt for anything else.
std::optional<Caption> TryParseCaption(std::string_view text);

// As TryParseCaption but throws lcagent::Error quoting the text and the accepted forms.
Caption ParseCaption(std::string_view text);

}  // namespace lcagent

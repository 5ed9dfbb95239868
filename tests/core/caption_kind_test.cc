// The caption-kind table: the vocabulary it enumerates is the VLM's, index for index.
#include "core/caption_kind.h"

#include <gtest/gtest.h>

#include "core/caption.h"
#include "core/error.h"

namespace lcagent {
namespace {

TEST(CaptionKindTest, VocabularyOrderIsTheVlms) {
  // The VLM is indexed by this order: changing it breaks every trained model.
  const std::vector<std::string> want = {
      "The robot is grasping the red object",        "The robot is grasping the green object",
      "The robot is grasping the blue object",       "The red object is on top of the green object",
      "The red object is on top of the blue object", "The green object is on top of the red object",
      "The green object is on top of the blue object", "The blue object is on top of the red object",
      "The blue object is on top of the green object"};
  static_assert(kNumCaptions == 9, "the paper's 9 captions");
  ASSERT_EQ(want.size(), AllCaptions().size());
  for (int i = 0; i < kNumCaptions; ++i) EXPECT_EQ(CaptionText(AllCaptions()[i]), want[i]) << i;
}

TEST(CaptionKindTest, IndexMatchesAllCaptionsOrder) {
  for (int i = 0; i < kNumCaptions; ++i) EXPECT_EQ(CaptionIndex(AllCaptions()[i]), i);
  EXPECT_EQ(CaptionIndex(GraspingCaption(Color::kBlue)), 2);
  EXPECT_EQ(CaptionIndex(OnTopCaption(Color::kGreen, Color::kBlue)), 6);
  EXPECT_EQ(CaptionIndex(OnTopCaption(Color::kBlue, Color::kGreen)), 8);
}

TEST(CaptionKindTest, EveryCaptionRoundTripsThroughItsText) {
  for (const Caption& c : AllCaptions()) {
    EXPECT_EQ(ParseCaption(CaptionText(c)), c) << CaptionText(c);
    EXPECT_EQ(TryParseCaption(CaptionText(c) + "."), c);
  }
}

TEST(CaptionKindTest, RowsSizeTheVocabulary) {
  EXPECT_EQ(FirstCaptionOf(CaptionKind::kGrasping), 0);
  EXPECT_EQ(FirstCaptionOf(CaptionKind::kOnTop), 3);
  EXPECT_EQ(CaptionsOfArity(1), 3);
  EXPECT_EQ(CaptionsOfArity(2), 6);
  for (size_t k = 0; k < kCaptionKinds.size(); ++k) {
    const CaptionKindSpec& spec = kCaptionKinds[k];
    EXPECT_EQ(static_cast<size_t>(spec.kind), k);
    EXPECT_EQ(&CaptionKindOf(spec.kind), &spec);
    for (int i = FirstCaptionOf(spec.kind); i < FirstCaptionOf(spec.kind) + CaptionsOfArity(spec.arity); ++i) {
      EXPECT_EQ(AllCaptions()[i].kind, spec.kind) << i;
    }
  }
}

TEST(CaptionKindTest, ParseErrorListsTheWordings) {
  try {
    ParseCaption("The robot waves");
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()),
              "not a caption: 'The robot waves'; captions read 'The robot is grasping the X object' or "
              "'The X object is on top of the Y object' with X, Y among red, green, blue");
  }
}

}  // namespace
}  // namespace lcagent

#include "core/caption.h"

#include <set>

#include <gtest/gtest.h>

#include "core/error.h"

namespace lcagent {
namespace {

TEST(CaptionTest, VocabularyIsThePapersNine) {
  std::set<std::string> texts;
  for (const Caption& c : AllCaptions()) texts.insert(CaptionText(c));
  EXPECT_EQ(texts.size(), 9u);
  EXPECT_TRUE(texts.count("The robot is grasping the green object"));
  EXPECT_TRUE(texts.count("The blue object is on top of the red object"));
}

TEST(CaptionTest, IndexMatchesVocabularyOrder) {
  for (int i = 0; i < kNumCaptions; ++i) EXPECT_EQ(CaptionIndex(AllCaptions()[i]), i);
}

// The VLM's label columns and the vocabulary embeddings are laid out in this order: a text out of
// place would score every frame against the wrong caption.
TEST(CaptionTest, AllTextsAreTheVocabularyInIndexOrder) {
  const std::vector<std::string> texts = AllCaptionTexts();
  ASSERT_EQ(texts.size(), static_cast<std::size_t>(kNumCaptions));
  for (int i = 0; i < kNumCaptions; ++i) EXPECT_EQ(ParseCaption(texts[i]), AllCaptions()[i]) << texts[i];
  EXPECT_EQ(texts[4], "The red object is on top of the blue object");
}

TEST(CaptionTest, ParsesExactWordingOnly) {
  EXPECT_EQ(ParseCaption("the red object is on top of the  blue object."),
            OnTopCaption(Color::kRed, Color::kBlue));
  EXPECT_FALSE(TryParseCaption("The red object is on the blue object"));
  EXPECT_FALSE(TryParseCaption("The red object is on top of the red object"));
  EXPECT_THROW(ParseCaption("The robot is holding the red object"), Error);
}

TEST(CaptionTest, OnTopOfItselfIsAnError) {
  EXPECT_THROW(OnTopCaption(Color::kGreen, Color::kGreen), Error);
}

}  // namespace
}  // namespace lcagent

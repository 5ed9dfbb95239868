#include "core/text.h"

#include <gtest/gtest.h>

namespace lcagent {
namespace {

TEST(TextTest, TrimSplitJoin) {
  EXPECT_EQ(Trim("  a b \n"), "a b");
  EXPECT_EQ(Join(SplitWords(" grasp  the\tred "), "_"), "grasp_the_red");
  EXPECT_EQ(ToLower("Stack"), "stack");
}

TEST(TextTest, EditDistance) {
  EXPECT_EQ(EditDistance("", ""), 0);
  EXPECT_EQ(EditDistance("train", "train"), 0);
  EXPECT_EQ(EditDistance("trian", "train"), 2);  // a swap is two edits
  EXPECT_EQ(EditDistance("kitten", "sitting"), 3);
  EXPECT_EQ(EditDistance("", "abc"), 3);
}

TEST(TextTest, ClosestNameIsATypoOrNothing) {
  const std::vector<std::string> commands = {"train", "train-skills", "eval", "render", "run", "plan"};
  EXPECT_EQ(ClosestName("trian", commands), "train");
  EXPECT_EQ(ClosestName("train-skill", commands), "train-skills");
  EXPECT_EQ(ClosestName("evl", commands), "eval");
  EXPECT_EQ(ClosestName("juggle", commands), "");
}

}  // namespace
}  // namespace lcagent

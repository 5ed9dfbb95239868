// The shared vocabulary: each reader folds exactly the synonyms it folded before the lists were
// shared (the template planner tells plurals apart, the plan parser reads inflections and copulas).
#include "core/vocabulary.h"

#include <set>
#include <string>

#include <gtest/gtest.h>

namespace lcagent {
namespace {

TEST(VocabularyTest, AWordHasOneGroupPerReader) {
  for (VocabularyReader reader : {kTaskReader, kInstructionReader, kPlanReader}) {
    std::set<std::string_view> seen;
    for (const SynonymGroup& g : SynonymGroups()) {
      if (!(g.readers & reader)) continue;
      for (std::string_view w : g.words) EXPECT_TRUE(seen.insert(w).second) << w << " for reader " << reader;
    }
  }
}

TEST(VocabularyTest, TheTaskReaderFoldsNothing) {
  for (const SynonymGroup& g : SynonymGroups()) EXPECT_FALSE(g.readers & kTaskReader) << g.canonical;
  EXPECT_EQ(FoldWord("cube", kTaskReader), "cube");
}

TEST(VocabularyTest, InstructionsKeepPluralsAndBaseVerbs) {
  EXPECT_EQ(FoldWord("cube", kInstructionReader), "object");
  EXPECT_EQ(FoldWord("one", kInstructionReader), "object");
  EXPECT_EQ(FoldWord("blocks", kInstructionReader), "objects");
  EXPECT_EQ(FoldWord("pieces", kInstructionReader), "objects");
  EXPECT_EQ(FoldWord("item", kInstructionReader), "item");
  EXPECT_EQ(FoldWord("position", kInstructionReader), "stack");
  EXPECT_EQ(FoldWord("take", kInstructionReader), "grasp");
  EXPECT_EQ(FoldWord("lift", kInstructionReader), "grasp");
  EXPECT_EQ(FoldWord("grasping", kInstructionReader), "grasping");
  EXPECT_EQ(FoldWord("create", kInstructionReader), "build");
  EXPECT_EQ(FoldWord("robot", kInstructionReader), "robot");
  EXPECT_EQ(FoldWord("now", kInstructionReader), "now");
}

TEST(VocabularyTest, PlanListsFoldNumberInflectionsAndCopulas) {
  EXPECT_EQ(FoldWord("blocks", kPlanReader), "object");
  EXPECT_EQ(FoldWord("item", kPlanReader), "object");
  EXPECT_EQ(FoldWord("bricks", kPlanReader), "bricks");
  EXPECT_EQ(FoldWord("placed", kPlanReader), "stack");
  EXPECT_EQ(FoldWord("position", kPlanReader), "position");
  EXPECT_EQ(FoldWord("holding", kPlanReader), "grasp");
  EXPECT_EQ(FoldWord("take", kPlanReader), "take");
  EXPECT_EQ(FoldWord("gripper", kPlanReader), "robot");
  EXPECT_EQ(FoldWord("currently", kPlanReader), "is");
  EXPECT_EQ(FoldWord("onto", kPlanReader), "on");
  EXPECT_EQ(FoldWord("build", kPlanReader), "build");
}

TEST(VocabularyTest, ColoursAndRoles) {
  EXPECT_EQ(ColorWord("green"), Color::kGreen);
  EXPECT_FALSE(ColorWord("Green"));  // the readers lower-case first
  EXPECT_FALSE(ColorWord("yellow"));
  EXPECT_TRUE(HasWordRole("yellow", WordRole::kOtherColour));
  EXPECT_FALSE(HasWordRole("red", WordRole::kOtherColour));
  EXPECT_TRUE(HasWordRole("kindly", WordRole::kPolite));
  EXPECT_TRUE(HasWordRole(",", WordRole::kPolite));
  EXPECT_TRUE(HasWordRole("4", WordRole::kWrongCount));
  EXPECT_FALSE(HasWordRole("three", WordRole::kWrongCount));
  EXPECT_TRUE(HasWordRole("beside", WordRole::kOtherRelation));
  EXPECT_TRUE(HasWordRole("sub-goals", WordRole::kListFiller));
  EXPECT_TRUE(HasWordRole("never", WordRole::kNegation));
  EXPECT_FALSE(HasWordRole("object", WordRole::kListFiller));
  EXPECT_EQ(ObjectPhrase(Color::kBlue), "the blue object");
}

}  // namespace
}  // namespace lcagent

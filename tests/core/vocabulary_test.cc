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

TEST(VocabularyTest, EachReaderFoldsItsOwnSynonyms) {
  struct Row {
    const char* word;
    const char* instruction;  // as the template planner folds it
    const char* plan;         // as the plan parser folds it
  };
  // Instructions keep plurals apart and read base verbs; lists fold number, inflections, copulas.
  const Row rows[] = {
      {"cube", "object", "object"},      {"one", "object", "object"},      {"blocks", "objects", "object"},
      {"pieces", "objects", "pieces"},   {"bricks", "objects", "bricks"},  {"item", "item", "object"},
      {"position", "stack", "position"}, {"placed", "placed", "stack"},    {"take", "grasp", "take"},
      {"lift", "grasp", "grasp"},        {"holding", "holding", "grasp"},  {"create", "build", "create"},
      {"robot", "robot", "robot"},       {"gripper", "gripper", "robot"},  {"now", "now", "is"},
      {"currently", "currently", "is"},  {"onto", "on", "on"},             {"an", "the", "the"},
  };
  for (const Row& r : rows) {
    EXPECT_EQ(FoldWord(r.word, kInstructionReader), r.instruction) << r.word;
    EXPECT_EQ(FoldWord(r.word, kPlanReader), r.plan) << r.word;
  }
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

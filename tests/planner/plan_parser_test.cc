#include "planner/plan_parser.h"

#include <gtest/gtest.h>

#include <cctype>
#include <random>
#include <set>

namespace lcagent {
namespace {

using C = Color;

const std::vector<Caption> kRedOnBlue = {GraspingCaption(C::kRed), OnTopCaption(C::kRed, C::kBlue)};

TEST(PlanParserTest, ReadsTheCommonListShapes) {
  const std::vector<std::string> texts = {
      "1. The robot is grasping the red object\n2. The red object is on top of the blue object",
      "- The robot is grasping the red object.\n- The red object is on top of the blue object.",
      "* the robot is grasping the red object\n* the red object is on top of the blue object",
      "[\"The robot is grasping the red object\", \"The red object is on top of the blue object\"]",
      "['The robot is grasping the red object', 'The red object is on top of the blue object']",
      "The robot is grasping the red object, The red object is on top of the blue object.",
      "The robot is grasping the red object; the red object is on top of the blue object",
      "1) THE ROBOT IS GRASPING THE RED OBJECT 2) THE RED OBJECT IS ON TOP OF THE BLUE OBJECT",
      // T5's vocabulary has no newline: lists come back as one run of sentences.
      "The robot is grasping the red object The red object is on top of the blue object",
      "Sub-goals: 1. The robot is grasping the red object. 2. The red object is on top of the blue object.",
      "\xE2\x80\xA2 The robot is grasping the red block\n\xE2\x80\xA2 The red cube is on the blue cube",
      "Step 1: grasp the red object. Step 2: the red object is placed onto the blue object!",
      "First, the robot is grasping the red object, and then the red object is on top of the blue object.",
      "\xE2\x80\x9CThe robot is grasping the red object\xE2\x80\x9D, \xE2\x80\x9CThe red object is on top of the blue object\xE2\x80\x9D",
  };
  for (const std::string& t : texts) {
    const ParsedPlan p = ParsePlanText(t);
    EXPECT_EQ(p.Subgoals(), kRedOnBlue) << t;
    EXPECT_TRUE(p.Unmapped().empty()) << t << " -> " << (p.Unmapped().empty() ? "" : p.Unmapped()[0]);
  }
}

TEST(PlanParserTest, ReportsUnmappedItemsInsteadOfDroppingThem) {
  const ParsedPlan p = ParsePlanText(
      "1. The robot is grasping the red object\n2. The robot waves at the camera\n"
      "3. The red object is on top of the blue object");
  EXPECT_EQ(p.Subgoals(), kRedOnBlue);
  ASSERT_EQ(p.items.size(), 3u);
  EXPECT_FALSE(p.items[1].caption.has_value());
  EXPECT_EQ(p.items[1].text, "The robot waves at the camera");
  ASSERT_EQ(p.Unmapped().size(), 1u);
  EXPECT_NE(p.Unmapped()[0].find("waves"), std::string::npos);
}

TEST(PlanParserTest, NegationsAndSelfStacksAreNotMapped) {
  ParsedPlan p = ParsePlanText("The robot is not grasping the red object");
  EXPECT_TRUE(p.Subgoals().empty());
  ASSERT_EQ(p.Unmapped().size(), 1u);
  EXPECT_NE(p.Unmapped()[0].find("negated"), std::string::npos);
  p = ParsePlanText("The red object isn't on top of the blue object");
  EXPECT_TRUE(p.Subgoals().empty());
  p = ParsePlanText("The red object is on top of the red object");
  EXPECT_TRUE(p.Subgoals().empty());
  ASSERT_EQ(p.Unmapped().size(), 1u);
  EXPECT_NE(p.Unmapped()[0].find("itself"), std::string::npos);
  p = ParsePlanText("The red object is next to the blue object");
  EXPECT_TRUE(p.Subgoals().empty());
  EXPECT_EQ(p.Unmapped().size(), 1u);
}

TEST(PlanParserTest, HeadersAndContinuationsAreReported) {
  const ParsedPlan p = ParsePlanText("Sub-goals: The robot is grasping the blue object.\nTask: Grasp the red object");
  EXPECT_EQ(p.Subgoals(), (std::vector<Caption>{GraspingCaption(C::kBlue), GraspingCaption(C::kRed)}));
  EXPECT_EQ(p.headers, (std::vector<std::string>{"Sub-goals", "Task"}));
}

TEST(PlanParserTest, ResolvesItToTheLastObject) {
  EXPECT_EQ(ParsePlanText("Pick up the red block and put it on the blue block").Subgoals(), kRedOnBlue);
}

TEST(PlanParserTest, FormatRoundTripsEveryCaption) {
  std::vector<Caption> all(AllCaptions().begin(), AllCaptions().end());
  EXPECT_EQ(ParsePlanText(FormatPlanText(all)).Subgoals(), all);
  EXPECT_EQ(FormatPlanText({}), "");
  EXPECT_TRUE(ParsePlanText("").items.empty());
}

// Random perturbations of valid lists: the captions always come back, in order, nothing unmapped.
TEST(PlanParserFuzzTest, PerturbedValidListsParseExactly) {
  std::mt19937 rng(7);
  auto pick = [&](int n) { return static_cast<int>(rng() % static_cast<unsigned>(n)); };
  const std::vector<std::string> objects = {"object", "block", "cube", "Object", "BLOCK"};
  const std::vector<std::string> seps = {"\n", ", ", "; ", ". ", "\n\n", " ", "\r\n", " | "};
  for (int trial = 0; trial < 2000; ++trial) {
    const int n = 1 + pick(6);
    std::vector<Caption> want;
    std::string text = pick(4) == 0 ? "Sub-goals:\n" : "";
    const int style = pick(5);  // 0 numbered, 1 bulleted, 2 bracketed, 3 plain, 4 quoted
    if (style == 2) text += "[";
    for (int k = 0; k < n; ++k) {
      const Caption c = AllCaptions()[pick(kNumCaptions)];
      want.push_back(c);
      std::string s = CaptionText(c);
      // Synonyms for "object" and "on top of".
      const std::string obj = objects[pick(static_cast<int>(objects.size()))];
      for (size_t at = s.find("object"); at != std::string::npos; at = s.find("object", at + obj.size())) {
        s.replace(at, 6, obj);
      }
      if (pick(3) == 0) {
        const size_t at = s.find("on top of");
        if (at != std::string::npos) s.replace(at, 9, pick(2) ? "onto" : "on");
      }
      // Random casing and trailing punctuation.
      for (char& ch : s) {
        if (pick(8) == 0) ch = static_cast<char>(std::toupper(static_cast<unsigned char>(ch)));
      }
      if (pick(3) == 0) s += std::string(1 + pick(3), "!.?"[pick(3)]);
      if (pick(4) == 0) s = "  " + s + "\t";
      if (style == 0) s = std::to_string(k + 1) + (pick(2) ? ". " : ") ") + s;
      if (style == 1) s = std::string(pick(2) ? "- " : "* ") + s;
      if (style == 2 || style == 4) s = "\"" + s + "\"";
      if (k) text += style == 2 ? ", " : seps[pick(static_cast<int>(seps.size()))];
      text += s;
    }
    if (style == 2) text += "]";
    const ParsedPlan p = ParsePlanText(text);
    ASSERT_EQ(p.Subgoals(), want) << text;
    ASSERT_TRUE(p.Unmapped().empty()) << text << "\n-> " << p.Unmapped()[0];
  }
}

// Splits like the parser does for an alphabet without apostrophes or hyphens: runs of alnum.
std::vector<std::string> AlnumRuns(const std::string& s) {
  std::vector<std::string> out;
  std::string cur;
  for (char ch : s) {
    if (std::isalnum(static_cast<unsigned char>(ch))) {
      cur.push_back(static_cast<char>(std::tolower(static_cast<unsigned char>(ch))));
    } else if (!cur.empty()) {
      out.push_back(cur), cur.clear();
    }
  }
  if (!cur.empty()) out.push_back(cur);
  return out;
}

// Garbage made of caption words, fillers, junk and punctuation: never crashes, and every
// content word ends up in a mapped item, an unmapped item or a header (never silently dropped).
TEST(PlanParserFuzzTest, GarbageNeverCrashesAndNeverLosesWords) {
  std::mt19937 rng(11);
  auto pick = [&](int n) { return static_cast<int>(rng() % static_cast<unsigned>(n)); };
  const std::vector<std::string> vocab = {
      "the", "robot", "is", "grasping", "red", "green", "blue", "object", "on", "top", "of", "block",
      "and", "then", "not", "it", "put", "stack", "zebra", "1", "2", "qq", "x", "onto", "cube", "up",
      "pick", "next", "to", "Task", "holding", "A", "was"};
  const std::string punct = ",.;:\n[]\"()!?*|/";
  for (int trial = 0; trial < 3000; ++trial) {
    std::string text;
    const int n = pick(40);
    for (int k = 0; k < n; ++k) {
      if (pick(4) == 0) text += punct[pick(static_cast<int>(punct.size()))];
      text += pick(3) ? " " : "";
      text += vocab[pick(static_cast<int>(vocab.size()))];
    }
    const ParsedPlan p = ParsePlanText(text);
    std::multiset<std::string> covered;
    for (const PlanItem& it : p.items) {
      for (const std::string& w : AlnumRuns(it.text)) covered.insert(w);
      EXPECT_EQ(it.caption.has_value(), it.problem.empty()) << text;
    }
    for (const std::string& h : p.headers) {
      for (const std::string& w : AlnumRuns(h)) covered.insert(w);
    }
    for (const std::string& w : AlnumRuns(text)) {
      if (IsPlanFillerWord(w)) continue;
      ASSERT_TRUE(covered.count(w)) << "word '" << w << "' lost from: " << text;
    }
  }
}

// Arbitrary bytes (invalid UTF-8, NULs, control characters) never crash the parser.
TEST(PlanParserFuzzTest, RandomBytesNeverCrash) {
  std::mt19937 rng(3);
  for (int trial = 0; trial < 3000; ++trial) {
    std::string text(rng() % 200, '\0');
    for (char& ch : text) ch = static_cast<char>(rng() & 0xFF);
    if (trial % 3 == 0) text += " the red object is on top of the blue object \xE2\x80";
    const ParsedPlan p = ParsePlanText(text);
    for (const PlanItem& it : p.items) EXPECT_FALSE(it.text.empty());
  }
}

}  // namespace
}  // namespace lcagent

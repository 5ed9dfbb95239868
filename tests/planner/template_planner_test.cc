#include "planner/template_planner.h"

#include <gtest/gtest.h>

#include "core/error.h"
#include "planner/plan_parser.h"

namespace lcagent {
namespace {

using C = Color;

std::vector<Caption> PlanOf(const std::string& instruction) {
  return TemplatePlanner().Plan(instruction).subgoals;
}

// Expects an lcagent::Error whose message contains every fragment.
void ExpectError(const std::string& instruction, const std::vector<std::string>& fragments) {
  try {
    TemplatePlanner().Plan(instruction);
    FAIL() << "expected an error for '" << instruction << "'";
  } catch (const Error& e) {
    for (const std::string& f : fragments) {
      EXPECT_NE(std::string(e.what()).find(f), std::string::npos) << "missing '" << f << "' in: " << e.what();
    }
  }
}

TEST(TemplatePlannerTest, PapersFootnoteDecomposition) {
  // Section 5.1, footnote: "Stack the red object on the blue object" ->
  // ["The robot is grasping the red object", "The red object is on top of the blue object"].
  const PlanResult r = TemplatePlanner().Plan("Stack the red object on the blue object");
  ASSERT_EQ(r.subgoals.size(), 2u);
  EXPECT_EQ(CaptionText(r.subgoals[0]), "The robot is grasping the red object");
  EXPECT_EQ(CaptionText(r.subgoals[1]), "The red object is on top of the blue object");
  EXPECT_EQ(r.backend, "template");
  EXPECT_EQ(r.model, "builtin");
  EXPECT_TRUE(r.unmapped.empty());
  // The raw text is a list the output parser reads back to the same plan.
  EXPECT_EQ(ParsePlanText(r.raw_text).Subgoals(), r.subgoals);
}

TEST(TemplatePlannerTest, GraspIsOneSubgoal) {
  EXPECT_EQ(PlanOf("Grasp the green object"), (std::vector<Caption>{GraspingCaption(C::kGreen)}));
}

TEST(TemplatePlannerTest, TripleStackUsesTheCanonicalTower) {
  const std::vector<Caption> want = {GraspingCaption(C::kRed), OnTopCaption(C::kRed, C::kBlue),
                                     GraspingCaption(C::kGreen), OnTopCaption(C::kGreen, C::kRed)};
  EXPECT_EQ(PlanOf("Stack all three objects"), want);
  EXPECT_EQ(PlanOf("stack the three blocks"), want);
  EXPECT_EQ(PlanOf("Build a tower of all three cubes."), want);
  EXPECT_EQ(PlanOf("Stack all the objects on top of each other"), want);
  // Coherent: every "on top" sub-goal is preceded by grasping its object, and the tower holds.
  EXPECT_EQ(PlanOf("Stack the red object on the blue object and then the green object on the red object"), want);
}

TEST(TemplatePlannerTest, CompositionsConcatenate) {
  const std::vector<Caption> want = {GraspingCaption(C::kGreen), OnTopCaption(C::kGreen, C::kBlue),
                                     GraspingCaption(C::kRed), OnTopCaption(C::kRed, C::kGreen)};
  EXPECT_EQ(PlanOf("Stack the green object on the blue object and then the red object on the green object"), want);
  EXPECT_EQ(PlanOf("Put the green cube onto the blue cube, then place the red one on top of the green one."), want);
  EXPECT_EQ(PlanOf("stack green on blue; then red on green"), want);
  EXPECT_EQ(PlanOf("Stack the green block on the blue block and the red block on the green block"), want);
}

TEST(TemplatePlannerTest, Paraphrases) {
  const std::vector<Caption> red_on_blue = {GraspingCaption(C::kRed), OnTopCaption(C::kRed, C::kBlue)};
  for (const char* text : {"Stack the red object on top of the blue object.", "put the red block onto the blue block",
                           "Place the red cube on the blue cube", "  STACK   THE RED ONE ON THE BLUE ONE!! ",
                           "Please put the red block on top of the blue one", "Can you stack red on blue?",
                           "Pick up the red block and put it on the blue block", "move a red cube atop a blue cube",
                           "\xE2\x80\x9CStack the red object on the blue object\xE2\x80\x9D\xE2\x80\xA6"}) {
    EXPECT_EQ(PlanOf(text), red_on_blue) << text;
  }
  for (const char* text : {"Pick up the blue block", "grab the blue cube", "hold the blue object", "Take the blue one."}) {
    EXPECT_EQ(PlanOf(text), (std::vector<Caption>{GraspingCaption(C::kBlue)})) << text;
  }
}

TEST(TemplatePlannerTest, AgreesWithCoreTaskForms) {
  // Every text form core's TaskText writes plans to DecomposeTask of that task.
  for (Color x : kAllColors) {
    EXPECT_EQ(PlanOf(TaskText(GraspTask(x))), DecomposeTask(GraspTask(x)));
    for (Color y : kAllColors) {
      if (x == y) continue;
      const Task t = StackTask(x, y);
      EXPECT_EQ(UnderstandInstruction(TaskText(t)), t) << TaskText(t);
      EXPECT_EQ(PlanOf(TaskText(t)), DecomposeTask(t));
    }
  }
  EXPECT_EQ(UnderstandInstruction(TaskText(TripleStackTask())), TripleStackTask());
}

TEST(TemplatePlannerTest, RefusesEmptyInstruction) {
  ExpectError("", {"empty"});
  ExpectError("   \t ", {"empty"});
}

TEST(TemplatePlannerTest, RefusesUnknownColourNamingIt) {
  ExpectError("Grasp the purple object", {"unknown colour 'purple'", "red, green and blue"});
  ExpectError("Stack the red block on the yellow block", {"unknown colour 'yellow'"});
  ExpectError("Stack the teal cube on the red cube", {"unknown colour 'teal'"});
}

TEST(TemplatePlannerTest, RefusesObjectOnItself) {
  ExpectError("Stack the red object on the red object", {"on itself"});
  ExpectError("put the blue block on itself", {"on itself"});
}

TEST(TemplatePlannerTest, RefusesContradictoryOrders) {
  ExpectError("Stack the red object on the blue object and then the blue object on the red object",
              {"contradict"});
  ExpectError("Stack the red object on the blue object and then the red object on the green object",
              {"contradict"});
  ExpectError("Stack the red object on the blue object and then the green object on the blue object",
              {"contradict"});
}

TEST(TemplatePlannerTest, RefusesWhatItDoesNotUnderstandClearly) {
  ExpectError("Throw the red object", {"unknown command 'throw'", "--planner t5"});
  ExpectError("Stack the red object under the blue object", {"only stacking on top"});
  ExpectError("Stack all four objects", {"three objects"});
  ExpectError("Stack the red object on the blue object and then grasp the green object", {"grasp"});
  ExpectError("Grasp the red object quickly", {"unexpected"});
  ExpectError("Stack the red object", {"expected 'on'"});
}

}  // namespace
}  // namespace lcagent

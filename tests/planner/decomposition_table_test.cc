// The README's table of template-planner decompositions, row for row: the task-kind table must
// keep giving exactly these plans.
#include <gtest/gtest.h>

#include "core/task.h"
#include "planner/template_planner.h"

namespace lcagent {
namespace {

std::string PlanText(const std::string& instruction) {
  std::string out;
  for (const Caption& c : TemplatePlanner().Plan(instruction).subgoals) out += (out.empty() ? "" : "; ") + CaptionText(c);
  return out;
}

TEST(DecompositionTableTest, ReadmeRows) {
  const std::string grasp_red = "The robot is grasping the red object", grasp_green = "The robot is grasping the green object",
                    grasp_blue = "The robot is grasping the blue object";
  const std::string red_on_blue = "The red object is on top of the blue object",
                    green_on_red = "The green object is on top of the red object",
                    blue_on_green = "The blue object is on top of the green object",
                    green_on_blue = "The green object is on top of the blue object",
                    red_on_green = "The red object is on top of the green object";
  const std::string tower = grasp_red + "; " + red_on_blue + "; " + grasp_green + "; " + green_on_red;
  const std::vector<std::pair<std::string, std::string>> rows = {
      {"Grasp the red object", grasp_red},
      {"Stack the red object on the blue object", grasp_red + "; " + red_on_blue},
      {"Stack the green object on top of the red object", grasp_green + "; " + green_on_red},
      {"Stack all three objects", tower},
      {"Stack the red object on the blue object and then the green object on the red object", tower},
      {"Stack the blue object on the green object and then the red object on the blue object",
       grasp_blue + "; " + blue_on_green + "; " + grasp_red + "; " + red_on_blue},
      {"Pick up the blue block", grasp_blue},
      {"Put the red cube onto the blue one", grasp_red + "; " + red_on_blue},
      {"Place the green block on top of the blue block, then put the red block on the green block.",
       grasp_green + "; " + green_on_blue + "; " + grasp_red + "; " + red_on_green},
      {"Pick up the red block and put it on the blue block", grasp_red + "; " + red_on_blue},
      {"Build a tower of all three cubes", tower},
      {"Can you stack red on blue?", grasp_red + "; " + red_on_blue},
  };
  for (const auto& [instruction, plan] : rows) EXPECT_EQ(PlanText(instruction), plan) << instruction;
}

TEST(DecompositionTableTest, EveryTaskKindPlansInItsTextForm) {
  std::vector<Task> tasks = {TripleStackTask(), SequenceTask({{Color::kBlue, Color::kGreen}, {Color::kRed, Color::kBlue}})};
  for (Color x : kAllColors) {
    tasks.push_back(GraspTask(x));
    for (Color y : kAllColors)
      if (x != y) tasks.push_back(StackTask(x, y));
  }
  for (const Task& t : tasks) {
    EXPECT_EQ(UnderstandInstruction(TaskText(t)), t) << TaskText(t);
    EXPECT_EQ(TemplatePlanner().Plan(TaskText(t)).subgoals, DecomposeTask(t)) << TaskText(t);
  }
}

}  // namespace
}  // namespace lcagent

// The hand embodiment: its scene loads, a pick or place is the tool's physics bit for bit, its
// grip is drawn between open and closed, and no part of the tool is drawn.
#include "env/embodiment.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "env/stack_env.h"
#include "error_of.h"

namespace lcagent {
namespace {

using ::testing::HasSubstr;

TEST(EmbodimentTest, TheTableNamesBothAndRefusesOthers) {
  EXPECT_EQ(ParseEmbodiment("hand"), Embodiment::kHand);
  EXPECT_EQ(ParseEmbodiment("tool"), Embodiment::kTool);
  EXPECT_THAT(testing::ErrorOf([] { ParseEmbodiment("robot"); }), HasSubstr("use one of: tool, hand"));
}

TEST(EmbodimentTest, TheHandMovesTheCubesExactlyAsTheTool) {
  StackEnvConfig tool_config, hand_config;
  hand_config.scene_path = EmbodimentScenePath(Embodiment::kHand);
  StackEnv tool(tool_config, StackTask(Color::kRed, Color::kBlue));
  StackEnv hand(hand_config, StackTask(Color::kRed, Color::kBlue));
  tool.Reset(11);
  hand.Reset(11);
  ASSERT_EQ(tool.PhysicsStateSize(), hand.PhysicsStateSize());
  const Action actions[] = {{tool.state().object(Color::kRed).pos[0], tool.state().object(Color::kRed).pos[1]},
                            {tool.state().object(Color::kBlue).pos[0], tool.state().object(Color::kBlue).pos[1]}};
  for (const Action& a : actions) {
    const StepResult rt = tool.Step(a), rh = hand.Step(a);
    EXPECT_EQ(rt.physics_steps, rh.physics_steps);
    EXPECT_EQ(tool.PhysicsState(), hand.PhysicsState());
  }
  EXPECT_TRUE(hand.state().object(Color::kRed).pos[2] > 0.07);  // stacked, by either
}

TEST(EmbodimentTest, TheGripIsDrawnBetweenOpenAndClosedAndTheToolNever) {
  StackEnvConfig config;
  config.scene_path = EmbodimentScenePath(Embodiment::kHand);
  StackEnv hand(config, GraspTask(Color::kRed));
  GripPose pose(hand.model());
  EXPECT_EQ(pose.pairs(), 5);  // four fingers and a thumb
  const mjModel* m = hand.model();
  const int open = mj_name2id(m, mjOBJ_GEOM, "hand_f2_open"), closed = mj_name2id(m, mjOBJ_GEOM, "hand_f2_closed");
  const mjModel* p0 = pose.Pose(0.0);
  for (int k = 0; k < 3; ++k) EXPECT_DOUBLE_EQ(p0->geom_pos[3 * open + k], m->geom_pos[3 * open + k]);
  const mjModel* p1 = pose.Pose(1.0);
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(p1->geom_pos[3 * open + k], m->geom_pos[3 * closed + k], 1e-12);
  EXPECT_EQ(p1->geom_group[closed], 5);  // the twin is never drawn
  const mjModel* half = pose.Pose(0.5);
  EXPECT_NEAR(half->geom_pos[3 * open + 2], 0.5 * (m->geom_pos[3 * open + 2] + m->geom_pos[3 * closed + 2]), 1e-12);
  // Nothing of the robot is drawn: the suction geom is in a group cameras skip, and the tool's
  // rod does not exist in the hand scene.
  EXPECT_GE(m->geom_group[mj_name2id(m, mjOBJ_GEOM, "suction")], 3);
  EXPECT_EQ(mj_name2id(m, mjOBJ_GEOM, "tool_rod"), -1);
  StackEnv tool(StackEnvConfig{}, GraspTask(Color::kRed));
  EXPECT_EQ(GripPose(tool.model()).pairs(), 0);
}

}  // namespace
}  // namespace lcagent

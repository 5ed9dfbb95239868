// The held-out embodiments (hand, gripper): their scenes load, a pick or place is the tool's
// physics bit for bit, the grip is drawn between open and closed, no part of the tool is drawn, and
// no training scene holds any of their drawn geoms.
#include "env/embodiment.h"

#include <filesystem>
#include <set>
#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "core/assets.h"
#include "env/stack_env.h"
#include "error_of.h"

namespace lcagent {
namespace {

using ::testing::HasSubstr;

TEST(EmbodimentTest, TheTableNamesEachAndRefusesOthers) {
  EXPECT_EQ(ParseEmbodiment("hand"), Embodiment::kHand);
  EXPECT_EQ(ParseEmbodiment("tool"), Embodiment::kTool);
  EXPECT_EQ(ParseEmbodiment("gripper"), Embodiment::kGripper);
  EXPECT_THAT(testing::ErrorOf([] { ParseEmbodiment("robot"); }), HasSubstr("use one of: tool, hand, gripper"));
}

class HeldOutEmbodimentTest : public ::testing::TestWithParam<Embodiment> {};

TEST_P(HeldOutEmbodimentTest, MovesTheCubesExactlyAsTheTool) {
  StackEnvConfig tool_config, hand_config;
  hand_config.scene_path = EmbodimentScenePath(GetParam());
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

TEST_P(HeldOutEmbodimentTest, DrawsNothingOfTheToolAndClosesItsGrip) {
  StackEnvConfig config;
  config.scene_path = EmbodimentScenePath(GetParam());
  StackEnv env(config, GraspTask(Color::kRed));
  const mjModel* m = env.model();
  EXPECT_GE(m->geom_group[mj_name2id(m, mjOBJ_GEOM, "suction")], 3);
  EXPECT_EQ(mj_name2id(m, mjOBJ_GEOM, "tool_rod"), -1);
  EXPECT_EQ(GripPose(m).pairs(), GetParam() == Embodiment::kHand ? 5 : 2);  // fingers and thumb; two jaws
}

INSTANTIATE_TEST_SUITE_P(HandAndGripper, HeldOutEmbodimentTest,
                         ::testing::Values(Embodiment::kHand, Embodiment::kGripper),
                         [](const auto& info) { return std::string(EmbodimentOf(info.param).name); });

// The hand and the gripper are never in training data: no scene file under assets/ other than
// their own holds a geom named as one of their drawn geoms, or one of the same shape, size and
// place on the tool. (The training scene's holder geoms are generic primitives the variety draws
// at random; they are not drawn in the plain scene at all.)
TEST(EmbodimentTest, NoTrainingSceneHoldsAGeomOfAHeldOutEmbodiment) {
  std::set<std::string> held_out;
  for (const EmbodimentEntry& row : AllEmbodiments())
    if (row.kind != Embodiment::kTool) held_out.insert(row.scene);
  int training_scenes = 0;
  for (const auto& entry : std::filesystem::directory_iterator(AssetDir())) {
    const std::string file = entry.path().filename().string();
    if (entry.path().extension() != ".xml" || held_out.count(file)) continue;
    ++training_scenes;
    StackEnvConfig config;
    config.scene_path = entry.path().string();
    StackEnv train(config, GraspTask(Color::kRed));
    const mjModel* t = train.model();
    for (const std::string& scene : held_out) {
      StackEnvConfig held_config;
      held_config.scene_path = AssetPath(scene);
      StackEnv held(held_config, GraspTask(Color::kRed));
      const mjModel* h = held.model();
      const int tool = mj_name2id(h, mjOBJ_BODY, "tool");
      for (int g = 0; g < h->ngeom; ++g) {
        if (h->geom_bodyid[g] != tool || h->geom_group[g] >= 3) continue;  // the drawn geoms of the hand or gripper
        const std::string name = mj_id2name(h, mjOBJ_GEOM, g);
        EXPECT_EQ(mj_name2id(t, mjOBJ_GEOM, name.c_str()), -1) << file << " holds " << scene << "'s geom " << name;
        for (int k = 0; k < t->ngeom; ++k) {
          bool same = t->geom_type[k] == h->geom_type[g];
          for (int i = 0; i < 3; ++i) same = same && t->geom_size[3 * k + i] == h->geom_size[3 * g + i] &&
                                             t->geom_pos[3 * k + i] == h->geom_pos[3 * g + i];
          EXPECT_FALSE(same) << file << "'s geom " << mj_id2name(t, mjOBJ_GEOM, k) << " is " << scene << "'s " << name;
        }
      }
    }
    // Every holder geom of a training scene is hidden unless the variety draws it.
    for (int k = 0; k < t->ngeom; ++k) {
      const char* name = mj_id2name(t, mjOBJ_GEOM, k);
      if (name != nullptr && std::string(name).rfind("holder_", 0) == 0) {
        EXPECT_EQ(t->geom_group[k], 5) << name;
      }
    }
  }
  EXPECT_GE(training_scenes, 1);  // the stack scene at least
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

#include "env/stack_env.h"

#include <cstdlib>

#include <gtest/gtest.h>

#include "core/error.h"
#include "temp_dir.h"

namespace lcagent {
namespace {

Action Above(const WorldState& s, Color c) { return {s.object(c).pos[0], s.object(c).pos[1]}; }

TEST(StackEnvTest, ResetIsDeterministicAndSpreadsCubes) {
  StackEnv a({}, GraspTask(Color::kRed)), b({}, GraspTask(Color::kRed));
  const WorldState sa = a.Reset(7), sb = b.Reset(7);
  for (int i = 0; i < kNumColors; ++i) {
    for (int k = 0; k < 3; ++k) EXPECT_DOUBLE_EQ(sa.objects[i].pos[k], sb.objects[i].pos[k]);
    EXPECT_NEAR(sa.objects[i].pos[2], 0.025, 0.003);
    EXPECT_TRUE(sa.objects[i].touches_basket);
  }
  const WorldState sc = a.Reset(8);
  EXPECT_NE(sa.objects[0].pos[0], sc.objects[0].pos[0]);
  for (int i = 0; i < kNumColors; ++i)
    for (int j = 0; j < i; ++j)
      EXPECT_GT(std::hypot(sa.objects[i].pos[0] - sa.objects[j].pos[0],
                           sa.objects[i].pos[1] - sa.objects[j].pos[1]),
                0.07);
}

TEST(StackEnvTest, PickAboveACubeGraspsItAndSolvesGrasp) {
  StackEnv env({}, GraspTask(Color::kGreen));
  const WorldState s0 = env.Reset(3);
  const StepResult r = env.Step(Above(s0, Color::kGreen));
  EXPECT_EQ(r.primitive, Primitive::kPick);
  EXPECT_EQ(env.state().held, ColorIndex(Color::kGreen));
  EXPECT_GT(env.state().object(Color::kGreen).pos[2], 0.1) << "the grasped cube is lifted";
  EXPECT_TRUE(r.solved);
  EXPECT_EQ(r.reward, 1.0);
  EXPECT_TRUE(r.done);
}

TEST(StackEnvTest, PickOnEmptyFloorGraspsNothing) {
  StackEnv env({}, GraspTask(Color::kRed));
  WorldState s0 = env.Reset(3);
  // Find a workspace corner far from all cubes.
  for (double x : {-0.14, 0.14})
    for (double y : {-0.14, 0.14}) {
      bool free = true;
      for (const auto& o : s0.objects) free = free && std::hypot(o.pos[0] - x, o.pos[1] - y) > 0.08;
      if (!free) continue;
      const StepResult r = env.Step({x, y});
      EXPECT_EQ(r.primitive, Primitive::kPickNothing);
      EXPECT_EQ(env.state().held, kNothingHeld);
      EXPECT_FALSE(r.solved);
      return;
    }
  GTEST_SKIP() << "no free corner for this seed";
}

TEST(StackEnvTest, PickAndPlaceStacksRedOnBlue) {
  StackEnv env({}, StackTask(Color::kRed, Color::kBlue));
  const WorldState s0 = env.Reset(11);
  StepResult r = env.Step(Above(s0, Color::kRed));
  ASSERT_EQ(env.state().held, ColorIndex(Color::kRed));
  EXPECT_FALSE(r.solved) << "held is not stacked";
  r = env.Step(Above(env.state(), Color::kBlue));
  EXPECT_EQ(r.primitive, Primitive::kPlace);
  EXPECT_EQ(env.state().held, kNothingHeld);
  const ObjectState& red = env.state().object(Color::kRed);
  const ObjectState& blue = env.state().object(Color::kBlue);
  EXPECT_NEAR(red.pos[2] - blue.pos[2], 0.05, 0.005);
  EXPECT_TRUE(red.touches[ColorIndex(Color::kBlue)]);
  EXPECT_FALSE(red.touches_basket);
  EXPECT_TRUE(r.solved);
  EXPECT_TRUE(r.done);
}

TEST(StackEnvTest, TripleStackByFourSteps) {
  StackEnv env({}, TripleStackTask());
  const WorldState s0 = env.Reset(5);
  env.Step(Above(s0, Color::kRed));
  env.Step(Above(env.state(), Color::kBlue));
  env.Step(Above(env.state(), Color::kGreen));
  const StepResult r = env.Step(Above(env.state(), Color::kRed));
  EXPECT_TRUE(r.solved) << "green on red on blue";
  EXPECT_NEAR(env.state().object(Color::kGreen).pos[2], 0.125, 0.01);
}

TEST(StackEnvTest, SameSeedAndActionsGiveSameStates) {
  auto run = [] {
    StackEnv env({}, TripleStackTask());
    env.Reset(42);
    std::vector<double> zs;
    for (Action a : {Action{0.01, 0.02}, Action{-0.05, 0.07}, Action{0.1, -0.1}, Action{0.0, 0.0}}) {
      if (env.done()) break;
      env.Step(a);
      for (const auto& o : env.state().objects) zs.insert(zs.end(), o.pos.begin(), o.pos.end());
    }
    return zs;
  };
  EXPECT_EQ(run(), run());
}

TEST(StackEnvTest, ActionOutsideWorkspaceIsAClearError) {
  StackEnv env({}, GraspTask(Color::kRed));
  env.Reset(0);
  try {
    env.Step({0.5, 0.0});
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("outside the workspace"), std::string::npos) << e.what();
  }
  EXPECT_THROW(env.Step({std::nan(""), 0.0}), Error);
}

TEST(StackEnvTest, HorizonEndsTheEpisode) {
  StackEnvConfig cfg;
  cfg.horizon = 2;
  StackEnv env(cfg, TripleStackTask());
  env.Reset(0);
  EXPECT_FALSE(env.Step({0.14, 0.14}).done);
  EXPECT_TRUE(env.Step({0.14, 0.14}).done);
  EXPECT_THROW(env.Step({0.0, 0.0}), Error);
}

}  // namespace
}  // namespace lcagent

namespace lcagent {
namespace {

TEST(StackEnvSnapshotTest, RestoreReplaysTheSameFuture) {
  StackEnv env({}, TripleStackTask());
  const WorldState s0 = env.Reset(9);
  env.Step({s0.object(Color::kRed).pos[0], s0.object(Color::kRed).pos[1]});  // holding red
  const EnvSnapshot snap = env.Snapshot();
  auto future = [&] {
    env.Step({0.02, -0.03});
    env.Step({0.1, 0.1});
    return env.state();
  };
  const WorldState a = future();
  env.Restore(snap);
  EXPECT_EQ(env.state().held, ColorIndex(Color::kRed));
  EXPECT_EQ(env.steps(), 1);
  const WorldState b = future();
  for (int i = 0; i < kNumColors; ++i)
    for (int k = 0; k < 3; ++k) EXPECT_DOUBLE_EQ(a.objects[i].pos[k], b.objects[i].pos[k]);
  EXPECT_EQ(a.held, b.held);
  // A snapshot also restores into another env of the same scene.
  StackEnv other(env.model(), env.config(), TripleStackTask());
  other.Restore(snap);
  EXPECT_EQ(other.state().held, ColorIndex(Color::kRed));
}

}  // namespace
}  // namespace lcagent

namespace lcagent {
namespace {

// The scene is plain MJCF: Debian's stock MuJoCo tools must load it too.
TEST(SceneFileTest, LoadsInStockMujocoCompile) {
  if (std::system("command -v mujoco-compile > /dev/null 2>&1") != 0) GTEST_SKIP() << "mujoco-compile not installed";
  const testing::TempDir tmp;
  const std::string out = tmp / "stack_scene.mjb";
  const std::string cmd = "mujoco-compile '" + std::string(LCAGENT_ASSET_DIR) + "/stack_scene.xml' '" + out + "' > /dev/null 2>&1";
  EXPECT_EQ(std::system(cmd.c_str()), 0) << cmd;
  mjModel* m = mj_loadModel(out.c_str(), nullptr);
  ASSERT_NE(m, nullptr) << "mujoco-compile wrote no loadable model";
  EXPECT_EQ(m->ncam, 2);
  EXPECT_EQ(m->neq, 3);
  mj_deleteModel(m);
}

}  // namespace
}  // namespace lcagent

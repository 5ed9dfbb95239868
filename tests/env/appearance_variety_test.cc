// Appearance variety for the VLM's data: deterministic in its seed, only the drawing changes
// (the objects stay where the physics put them), and the plain look is kept for a share of samples.
#include "env/appearance_variety.h"

#include <gtest/gtest.h>

#include "env/stack_env.h"

namespace lcagent {
namespace {

TEST(AppearanceVarietyTest, DrawsLooksDeterministicallyWithoutMovingAnything) {
  StackEnv env({}, GraspTask(Color::kRed));
  env.Reset(5);
  AppearanceVariety a(env.model()), b(env.model());
  const int rod = mj_name2id(env.model(), mjOBJ_GEOM, "tool_rod");
  const int red = mj_name2id(env.model(), mjOBJ_BODY, "red");
  int varied = 0;
  bool rod_changed = false;
  for (uint64_t seed = 0; seed < 40; ++seed) {
    const mjModel* ma = a.Apply(env.data(), seed);
    const mjModel* mb = b.Apply(env.data(), seed);
    EXPECT_EQ(a.varied(), b.varied());
    for (int k = 0; k < 4; ++k) EXPECT_EQ(ma->geom_rgba[4 * rod + k], mb->geom_rgba[4 * rod + k]);
    for (int k = 0; k < 3; ++k) EXPECT_DOUBLE_EQ(a.Data()->xpos[3 * red + k], env.data()->xpos[3 * red + k]);
    varied += a.varied();
    if (!a.varied()) {
      for (int k = 0; k < 4; ++k) EXPECT_EQ(ma->geom_rgba[4 * rod + k], env.model()->geom_rgba[4 * rod + k]);
    } else {
      rod_changed |= ma->geom_size[3 * rod] != env.model()->geom_size[3 * rod];
    }
  }
  EXPECT_GT(varied, 20);  // 3 in 4 by default
  EXPECT_LT(varied, 40);
  EXPECT_TRUE(rod_changed);
}

}  // namespace
}  // namespace lcagent

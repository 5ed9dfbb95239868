// Appearance variety for the VLM's data: deterministic in its seed, only the drawing changes
// (the objects stay where the physics put them), and the plain look is kept for a share of samples.
#include "env/appearance_variety.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>
#include <string>

#include "core/assets.h"
#include "core/error.h"
#include "core/files.h"
#include "env/stack_env.h"
#include "error_of.h"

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

// Holders: a share of the varied samples draws a holder in place of the tool (the tool's geoms
// hidden, the palm and the arm drawn), deterministic in the seed; the other samples' draws are
// those of a variety without holders, so files made before holders existed are made again.
TEST(AppearanceVarietyTest, HoldersReplaceTheToolInTheirShareAndLeaveTheOtherDrawsAsBefore) {
  StackEnv env({}, GraspTask(Color::kRed));
  env.Reset(5);
  AppearanceRanges with;
  with.holder_fraction = 0.5;
  AppearanceVariety plain(env.model()), a(env.model(), with), b(env.model(), with);
  const int rod = mj_name2id(env.model(), mjOBJ_GEOM, "tool_rod"), suction = mj_name2id(env.model(), mjOBJ_GEOM, "suction");
  const int palm = mj_name2id(env.model(), mjOBJ_GEOM, "holder_0"), arm = mj_name2id(env.model(), mjOBJ_GEOM, "holder_8");
  const int red = mj_name2id(env.model(), mjOBJ_BODY, "red");
  int holders = 0, varied = 0;
  for (uint64_t seed = 0; seed < 80; ++seed) {
    const mjModel* mp = plain.Apply(env.data(), seed);
    const mjModel* ma = a.Apply(env.data(), seed);
    const mjModel* mb = b.Apply(env.data(), seed);
    ASSERT_EQ(a.varied(), plain.varied());
    ASSERT_EQ(a.holder(), b.holder());
    EXPECT_FALSE(plain.holder());
    varied += a.varied();
    for (int k = 0; k < 3; ++k) EXPECT_DOUBLE_EQ(a.Data()->xpos[3 * red + k], env.data()->xpos[3 * red + k]);
    for (int k = 0; k < 3; ++k) EXPECT_EQ(ma->geom_size[3 * palm + k], mb->geom_size[3 * palm + k]);
    if (a.holder()) {
      ++holders;
      EXPECT_TRUE(a.varied());
      EXPECT_EQ(ma->geom_group[rod], 5);
      EXPECT_EQ(ma->geom_group[suction], 5);
      EXPECT_EQ(ma->geom_group[palm], 0);
      EXPECT_EQ(ma->geom_group[arm], 0);
      // Palm-sized: up to 11 cm across, at least the cube's 5 cm; the arm leaves the basket.
      EXPECT_GE(2 * ma->geom_size[3 * palm], 0.05);
      EXPECT_LE(2 * ma->geom_size[3 * palm], 0.11);
      EXPECT_GT(a.Data()->geom_xpos[3 * arm + 2] - a.Data()->xpos[3 * mj_name2id(env.model(), mjOBJ_BODY, "tool") + 2], 0.05);
    } else {
      // As without holders: the tool drawn as the plain variety draws it, no holder geom drawn.
      for (int k = 0; k < 3; ++k) EXPECT_EQ(ma->geom_size[3 * rod + k], mp->geom_size[3 * rod + k]);
      for (int k = 0; k < 4; ++k) EXPECT_EQ(ma->geom_rgba[4 * suction + k], mp->geom_rgba[4 * suction + k]);
      EXPECT_EQ(ma->geom_group[palm], 5);
      EXPECT_EQ(ma->geom_group[rod], env.model()->geom_group[rod]);
    }
  }
  EXPECT_GT(holders, 0.5 * varied - 12);  // half of the varied ones
  EXPECT_LT(holders, 0.5 * varied + 12);
}

TEST(AppearanceVarietyTest, HoldersNeedTheScenesHolderGeoms) {
  // The stack scene without its holder_* lines (a scene written before holders existed).
  std::istringstream in(ReadTextFile(AssetPath("stack_scene.xml")));
  std::string text, line;
  while (std::getline(in, line))
    if (line.find("name=\"holder_") == std::string::npos) text += line + "\n";
  StackEnvConfig config;
  config.scene_path = ::testing::TempDir() + "/scene_without_holders.xml";
  std::ofstream(config.scene_path) << text;
  StackEnv env(config, GraspTask(Color::kRed));
  AppearanceVariety without_holders(env.model());  // the tool's variety needs none
  AppearanceRanges with;
  with.holder_fraction = 0.5;
  EXPECT_THAT(testing::ErrorOf([&] { AppearanceVariety(env.model(), with); }), ::testing::HasSubstr("'holder_0'"));
}

}  // namespace
}  // namespace lcagent

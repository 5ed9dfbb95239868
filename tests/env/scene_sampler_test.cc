#include "env/scene_sampler.h"

#include <algorithm>
#include <cmath>

#include <gtest/gtest.h>

#include "env/annotator.h"

namespace lcagent {
namespace {

int CountOnTop(const WorldState& s) {
  int n = 0;
  for (const Caption& c : TrueCaptions(s)) n += c.kind == CaptionKind::kOnTop;
  return n;
}

class SceneSamplerTest : public ::testing::Test {
 protected:
  SceneSamplerTest() : proto_({}, GraspTask(Color::kRed)), sampler_(proto_.model(), proto_.config()) {}
  StackEnv proto_;
  SceneSampler sampler_;
};

TEST_F(SceneSamplerTest, ScriptedKindsProduceTheirCaptions) {
  int stack_two = 0, stack_three = 0, held = 0, beside_clean = 0, held_and_stack = 0;
  const int n = 8;
  for (int seed = 0; seed < n; ++seed) {
    stack_two += CountOnTop(sampler_.Sample(SceneKind::kStackTwo, seed)) == 1;
    stack_three += CountOnTop(sampler_.Sample(SceneKind::kStackThree, seed)) == 2;
    held += sampler_.Sample(SceneKind::kHeld, seed).held != kNothingHeld;
    beside_clean += CountOnTop(sampler_.Sample(SceneKind::kBeside, seed)) == 0;
    const WorldState& s = sampler_.Sample(SceneKind::kStackTwoHeld, seed);
    held_and_stack += s.held != kNothingHeld && CountOnTop(s) == 1;
  }
  EXPECT_EQ(held, n);
  EXPECT_GE(stack_two, n - 1);
  EXPECT_GE(stack_three, n - 2);
  EXPECT_GE(held_and_stack, n - 2);
  EXPECT_GE(beside_clean, n - 2) << "beside is a near miss, not a stack";
}

TEST_F(SceneSamplerTest, MixGivesEveryCaptionPositivesAndIsDeterministic) {
  std::array<int, kNumCaptions> positives{};
  for (uint64_t i = 0; i < 120; ++i) {
    const auto labels = CaptionLabels(sampler_.Sample(SceneKindFor(5, i), i));
    for (int c = 0; c < kNumCaptions; ++c) positives[c] += labels[c];
  }
  for (int c = 0; c < kNumCaptions; ++c) EXPECT_GT(positives[c], 0) << CaptionText(AllCaptions()[c]);
  const Vec3 a = sampler_.Sample(SceneKind::kStackThree, 3).object(Color::kRed).pos;
  const Vec3 b = sampler_.Sample(SceneKind::kStackThree, 3).object(Color::kRed).pos;
  EXPECT_EQ(a, b);
}

// A held-in-motion scene is a moment of a pick and place with the cube held clear of everything:
// always held, its bottom at least 1 cm over the floor and any cube under it, at heights from low
// to the carry height, not only the carry height of kHeld.
TEST_F(SceneSamplerTest, HeldInMotionScenesHoldTheCubeAtHeightsBetweenTheFloorAndTheCarry) {
  double low = 1e9, high = -1e9;
  double carry = 0;
  for (int seed = 0; seed < 12; ++seed) {
    const WorldState& s = sampler_.Sample(SceneKind::kHeldInMotion, seed);
    ASSERT_NE(s.held, kNothingHeld) << seed;
    const Vec3 p = s.object(static_cast<Color>(s.held)).pos;
    double surface = 0;
    for (Color o : kAllColors) {
      const Vec3 q = s.object(o).pos;
      if (ColorIndex(o) != s.held && std::fabs(p[0] - q[0]) < 0.05 && std::fabs(p[1] - q[1]) < 0.05) surface = std::max(surface, q[2] + 0.025);
    }
    EXPECT_GE(p[2] - 0.025, surface + 0.01 - 1e-9) << seed;
    const double z = p[2];
    low = std::min(low, z), high = std::max(high, z);
    const WorldState& h = sampler_.Sample(SceneKind::kHeld, seed);
    carry = std::max(carry, h.object(static_cast<Color>(h.held)).pos[2]);
  }
  EXPECT_LT(low, 0.10);   // a cube's centre rests at 0.025 on the floor, 0.075 on another; 0.13 carried
  EXPECT_GT(high, low + 0.02);
  EXPECT_LE(high, carry + 0.01);  // carry heights differ by a millimetre or so with the scene
}

// The default mix never draws it (files made before it existed are made again); a share drawn from
// its own stream replaces that share of the mix and leaves the other samples' kinds as they were.
TEST(SceneKindForTest, HeldInMotionOnlyInItsShareAndTheRestOfTheMixUnchanged) {
  int in_motion = 0;
  for (uint64_t i = 0; i < 2000; ++i) {
    const SceneKind plain = SceneKindFor(5, i), mixed = SceneKindFor(5, i, 0.3);
    EXPECT_NE(plain, SceneKind::kHeldInMotion);
    if (mixed == SceneKind::kHeldInMotion) ++in_motion;
    else EXPECT_EQ(mixed, plain) << i;
  }
  EXPECT_GT(in_motion, 520);
  EXPECT_LT(in_motion, 680);
}

}  // namespace
}  // namespace lcagent

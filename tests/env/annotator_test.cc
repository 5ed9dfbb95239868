#include "env/annotator.h"

#include <gtest/gtest.h>

#include "env/stack_env.h"
#include "world_states.h"

namespace lcagent {
namespace {

using testing::B;
using testing::G;
using testing::R;

// Three cubes resting on the basket floor, apart, the tool above them.
WorldState Apart() {
  WorldState s = testing::CubesApart();
  s.tool_pos = {0, 0, 0.16};
  return s;
}

// Red resting squarely on blue.
WorldState RedOnBlue() {
  WorldState s = Apart();
  s.object(R).pos = {0.102, 0.003, 0.075};
  s.object(R).touches_basket = false;
  SetTouching(s, R, B);
  return s;
}

std::vector<std::string> Texts(const std::vector<Caption>& cs) {
  std::vector<std::string> out;
  for (const Caption& c : cs) out.push_back(CaptionText(c));
  return out;
}

TEST(AnnotatorTest, NoCaptionForCubesApart) { EXPECT_TRUE(TrueCaptions(Apart()).empty()); }

TEST(AnnotatorTest, OnTopInThePapersWording) {
  EXPECT_EQ(Texts(TrueCaptions(RedOnBlue())),
            std::vector<std::string>{"The red object is on top of the blue object"});
}

TEST(AnnotatorTest, GraspingInThePapersWording) {
  WorldState s = Apart();
  s.held = ColorIndex(G);
  s.object(G).pos = {0, 0, 0.13};
  s.object(G).touches_basket = false;
  s.object(G).touches_tool = true;
  EXPECT_EQ(Texts(TrueCaptions(s)), std::vector<std::string>{"The robot is grasping the green object"});
}

TEST(AnnotatorTest, TowerGivesBothRelationsOnly) {
  WorldState s = RedOnBlue();
  s.object(G).pos = {0.1, 0.001, 0.125};
  s.object(G).touches_basket = false;
  SetTouching(s, G, R);
  EXPECT_EQ(Texts(TrueCaptions(s)),
            (std::vector<std::string>{"The red object is on top of the blue object",
                                      "The green object is on top of the red object"}));
  EXPECT_FALSE(IsOnTop(s, G, B)) << "on top means directly on: green does not touch blue";
  EXPECT_TRUE(TaskSolved(TripleStackTask(), s));
  EXPECT_TRUE(TaskSolved(SequenceTask({{R, B}, {G, R}}), s));
  EXPECT_FALSE(TaskSolved(SequenceTask({{G, B}, {R, G}}), s));
}

TEST(AnnotatorTest, NearMissTouchingSideBySide) {
  WorldState s = Apart();
  s.object(R).pos = {0.05, 0, 0.025};  // beside blue, touching it, same height
  SetTouching(s, R, B);
  EXPECT_FALSE(IsOnTop(s, R, B));
  EXPECT_FALSE(IsOnTop(s, B, R));
}

TEST(AnnotatorTest, NearMissLeaningTiltedOnBlue) {
  // Red tilted against blue: higher and touching blue, but one edge still on the floor.
  WorldState s = Apart();
  s.object(R).pos = {0.06, 0, 0.045};
  s.object(R).quat = {0.966, 0, 0.259, 0};  // 30 degrees about y
  SetTouching(s, R, B);
  s.object(R).touches_basket = true;
  EXPECT_FALSE(IsOnTop(s, R, B));
}

TEST(AnnotatorTest, NearMissSlidingOffTheEdge) {
  WorldState s = RedOnBlue();
  s.object(R).pos = {0.155, 0, 0.07};  // 5.5 cm off centre: still touching, no longer on top
  EXPECT_FALSE(IsOnTop(s, R, B));
  s.object(R).pos = {0.149, 0, 0.07};  // 4.9 cm: within the rule
  EXPECT_TRUE(IsOnTop(s, R, B));
}

TEST(AnnotatorTest, NearMissHoveringAboveWithoutContact) {
  WorldState s = RedOnBlue();
  SetTouching(s, R, B, false);
  EXPECT_FALSE(IsOnTop(s, R, B));
}

TEST(AnnotatorTest, HeldOrTouchedByToolIsNotStacked) {
  WorldState s = RedOnBlue();
  s.object(R).touches_tool = true;
  EXPECT_FALSE(IsOnTop(s, R, B)) << "the robot still touches red";
  s = RedOnBlue();
  s.held = ColorIndex(R);
  EXPECT_FALSE(IsOnTop(s, R, B)) << "the gripper still holds red";
  EXPECT_EQ(Texts(TrueCaptions(s)), std::vector<std::string>{"The robot is grasping the red object"});
}

TEST(AnnotatorTest, HeightGapRule) {
  WorldState s = RedOnBlue();
  s.object(R).pos[2] = 0.044;  // only 1.9 cm higher
  EXPECT_FALSE(IsOnTop(s, R, B));
}

TEST(AnnotatorTest, LabelsMatchCaptionIndices) {
  const auto labels = CaptionLabels(RedOnBlue());
  for (int i = 0; i < kNumCaptions; ++i) EXPECT_EQ(labels[i], i == CaptionIndex(OnTopCaption(R, B))) << i;
}

// The actors never render the reset observation (agent/collector.h) because no caption can hold
// there: the cubes start apart on the floor with nothing held.
TEST(AnnotatorTest, NoCaptionHoldsAtReset) {
  StackEnv env({}, StackTask(R, B));
  for (uint64_t seed = 0; seed < 300; ++seed) {
    const WorldState s = env.Reset(seed);
    EXPECT_TRUE(TrueCaptions(s).empty()) << "seed " << seed;
  }
}

// Physics near-miss: red placed 4.6 cm off blue's centre tips over and leans or falls.
TEST(AnnotatorTest, PhysicalOverhangIsNotOnTop) {
  StackEnv env({}, StackTask(R, B));
  const WorldState s0 = env.Reset(11);
  env.Step({s0.object(R).pos[0], s0.object(R).pos[1]});
  const Vec3 b = env.state().object(B).pos;
  const double dx = b[0] > 0 ? -0.046 : 0.046;  // overhang towards the basket centre
  const StepResult r = env.Step({b[0] + dx, b[1]});
  EXPECT_FALSE(r.solved);
  EXPECT_FALSE(IsOnTop(env.state(), R, B));
  EXPECT_TRUE(env.state().object(R).touches_basket) << "red ended on the floor";
}

}  // namespace
}  // namespace lcagent

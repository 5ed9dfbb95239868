// The scripted demonstrator: its choices on hand-built states, and every task kind of the
// imitation experiment solved from several starts with real physics.
#include "env/expert.h"

#include <gtest/gtest.h>

#include "env/stack_env.h"

namespace lcagent {
namespace {

WorldState ScatteredCubes() {
  WorldState s;
  s.objects[0].pos = {-0.08, 0.0, 0.025};  // red
  s.objects[1].pos = {0.0, 0.05, 0.025};   // green
  s.objects[2].pos = {0.08, -0.02, 0.025}; // blue
  for (auto& o : s.objects) o.touches_basket = true;
  return s;
}

// Puts `object` on `support` (position and contact), resting.
void Stack(WorldState& s, Color object, Color support) {
  ObjectState& o = s.object(object);
  const ObjectState& b = s.object(support);
  o.pos = {b.pos[0], b.pos[1], b.pos[2] + 0.05};
  o.touches_basket = false;
  SetTouching(s, object, support);
}

TEST(ExpertTest, TripleStackShowsThePlannersCanonicalTower) {
  const auto p = ExpertPlacements(TripleStackTask());
  ASSERT_EQ(p.size(), 2u);
  EXPECT_EQ(p[0], (StackStep{Color::kRed, Color::kBlue}));
  EXPECT_EQ(p[1], (StackStep{Color::kGreen, Color::kRed}));
  EXPECT_TRUE(ExpertPlacements(GraspTask(Color::kRed)).empty());
}

TEST(ExpertTest, PicksTheObjectThenPlacesItOnTheSupport) {
  const Task task = StackTask(Color::kRed, Color::kBlue);
  WorldState s = ScatteredCubes();
  auto a = ExpertAction(task, s);
  ASSERT_TRUE(a);
  EXPECT_DOUBLE_EQ(a->x, -0.08);  // pick red at its centre
  EXPECT_DOUBLE_EQ(a->y, 0.0);
  s.held = ColorIndex(Color::kRed);
  s.object(Color::kRed).pos[2] = 0.14;
  a = ExpertAction(task, s);
  ASSERT_TRUE(a);
  EXPECT_DOUBLE_EQ(a->x, 0.08);  // place on blue's centre
  EXPECT_DOUBLE_EQ(a->y, -0.02);
  s.held = kNothingHeld;
  Stack(s, Color::kRed, Color::kBlue);
  EXPECT_FALSE(ExpertAction(task, s));  // solved: nothing left to do
}

TEST(ExpertTest, ClearsWhatCoversTheObjectOrTheSupportFirst) {
  WorldState s = ScatteredCubes();
  Stack(s, Color::kGreen, Color::kRed);  // green covers red
  auto a = ExpertAction(StackTask(Color::kRed, Color::kBlue), s);
  ASSERT_TRUE(a);
  EXPECT_DOUBLE_EQ(a->x, s.object(Color::kGreen).pos[0]);  // pick green off red first
  // Holding green when red is to go on blue: set green down away from the others.
  s = ScatteredCubes();
  s.held = ColorIndex(Color::kGreen);
  a = ExpertAction(StackTask(Color::kRed, Color::kBlue), s);
  ASSERT_TRUE(a);
  for (Color c : {Color::kRed, Color::kBlue}) {
    EXPECT_GT(std::hypot(a->x - s.object(c).pos[0], a->y - s.object(c).pos[1]), 0.06) << ColorName(c);
  }
  // The support covered: clear it.
  s = ScatteredCubes();
  Stack(s, Color::kGreen, Color::kBlue);
  a = ExpertAction(StackTask(Color::kRed, Color::kBlue), s);
  ASSERT_TRUE(a);
  EXPECT_DOUBLE_EQ(a->x, s.object(Color::kGreen).pos[0]);
}

TEST(ExpertTest, SolvesEveryKindOfTheExperimentWithPhysics) {
  const std::vector<Task> tasks = {GraspTask(Color::kBlue), StackTask(Color::kGreen, Color::kRed), TripleStackTask(),
                                   SequenceTask({{Color::kBlue, Color::kGreen}, {Color::kRed, Color::kBlue}})};
  for (const Task& task : tasks) {
    for (uint64_t seed = 0; seed < 4; ++seed) {
      StackEnv env({}, task);
      env.Reset(seed);
      int steps = 0;
      while (!env.done()) {
        const auto a = ExpertAction(task, env.state());
        if (!a) break;
        env.Step(*a);
        ++steps;
      }
      EXPECT_TRUE(TaskSolved(task, env.state())) << TaskText(task) << " seed " << seed;
      EXPECT_LE(steps, 2 * static_cast<int>(std::max<size_t>(1, ExpertPlacements(task).size())))
          << TaskText(task) << " seed " << seed;
    }
  }
}

}  // namespace
}  // namespace lcagent

#include "agent/relabel.h"

#include <gtest/gtest.h>

#include "core/error.h"

namespace lcagent::agent {
namespace {

std::vector<std::vector<bool>> Rows(std::initializer_list<std::vector<bool>> rows) { return rows; }

TEST(FindRewards, FirstDetectionOfEachSubgoalRewardsItsPrefix) {
  // o_0..o_4; sub-goal 0 ("grasping") at o_1 and again at o_3, sub-goal 1 ("on top") at o_4.
  const auto d = Rows({{false, false}, {true, false}, {false, false}, {true, false}, {false, true}});
  const auto r = FindRewards(d, 0);
  ASSERT_EQ(r.size(), 2u);
  EXPECT_EQ(r[0].length, 1);
  EXPECT_EQ(r[0].subgoal, 0);
  EXPECT_EQ(r[1].length, 4);
  EXPECT_EQ(r[1].subgoal, 1);
}

TEST(FindRewards, SubgoalTrueAtResetEarnsNothing) {
  const auto d = Rows({{true}, {true}, {false}, {true}});
  EXPECT_TRUE(FindRewards(d, 0).empty());
}

TEST(FindRewards, EnvRewardAddsItsPrefixAndLengthsAreDeduplicated) {
  const auto d = Rows({{false, false}, {true, false}, {false, true}});
  const auto r = FindRewards(d, 2);
  ASSERT_EQ(r.size(), 3u);
  EXPECT_EQ(r[0].length, 1);
  EXPECT_EQ(r[1].length, 2);
  EXPECT_EQ(r[1].subgoal, -1);  // the env reward sorts before the sub-goal of the same length
  EXPECT_EQ(r[2].subgoal, 1);
  const auto prefixes = RewardedPrefixes(r);
  ASSERT_EQ(prefixes.size(), 2u);
  EXPECT_EQ(prefixes[0].length, 1);
  EXPECT_EQ(prefixes[1].length, 2);
  EXPECT_EQ(prefixes[0].subgoal, 0);
  EXPECT_EQ(prefixes[1].subgoal, -1);  // the length-2 prefix is credited to the env reward
}

TEST(FindRewards, NoSubgoalsEnvRewardOnly) {
  const std::vector<std::vector<bool>> d(4, std::vector<bool>{});
  EXPECT_TRUE(FindRewards(d, 0).empty());
  const auto r = FindRewards(d, 3);
  ASSERT_EQ(r.size(), 1u);
  EXPECT_EQ(r[0].length, 3);
}

// Plan order: a sub-goal counts from the step that credited the one before it; a sub-goal never
// reached in order stops the chain.
TEST(FindRewards, PlanOrderCreditsSubgoalsOnlyInSequence) {
  // Sub-goals 0..2. Sub-goal 1 first holds at t = 1, before 0 (t = 2), and again at t = 3;
  // sub-goal 2 holds at t = 2 only, before 1 is credited (t = 3).
  const auto d = Rows({{false, false, false}, {false, true, false}, {true, false, true}, {false, true, false}});
  const auto any = FindRewards(d, 0);
  ASSERT_EQ(any.size(), 3u);
  EXPECT_EQ(any[0].length, 1);  // sub-goal 1 at t = 1
  EXPECT_EQ(any[0].subgoal, 1);
  const auto ordered = FindRewards(d, 0, /*plan_order=*/true);
  ASSERT_EQ(ordered.size(), 2u);
  EXPECT_EQ(ordered[0].length, 2);
  EXPECT_EQ(ordered[0].subgoal, 0);
  EXPECT_EQ(ordered[1].length, 3);
  EXPECT_EQ(ordered[1].subgoal, 1);  // its detection after 0, not the one at t = 1; 2 earns nothing
  // Sub-goal 0 never reached: nothing after it counts, the env reward still does.
  const auto stuck = FindRewards(Rows({{false, false}, {false, true}, {false, true}}), 2, true);
  ASSERT_EQ(stuck.size(), 1u);
  EXPECT_EQ(stuck[0].subgoal, -1);
  // Two sub-goals detected in the same observation both count there; t = 0 never does.
  const auto same = FindRewards(Rows({{true, true}, {true, true}}), 0, true);
  ASSERT_EQ(same.size(), 2u);
  EXPECT_EQ(same[0].length, 1);
  EXPECT_EQ(same[1].length, 1);
}

TEST(FindRewards, RejectsRaggedRowsAndImpossibleRewardSteps) {
  EXPECT_THROW(FindRewards(Rows({{false, false}, {true}}), 0), Error);
  EXPECT_THROW(FindRewards(Rows({{false}, {true}}), 2), Error);
  EXPECT_THROW(FindRewards(Rows({{false}, {true}}), -1), Error);
}

}  // namespace
}  // namespace lcagent::agent

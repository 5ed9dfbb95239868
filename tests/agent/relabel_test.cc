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

TEST(FindRewards, RejectsRaggedRowsAndImpossibleRewardSteps) {
  EXPECT_THROW(FindRewards(Rows({{false, false}, {true}}), 0), Error);
  EXPECT_THROW(FindRewards(Rows({{false}, {true}}), 2), Error);
  EXPECT_THROW(FindRewards(Rows({{false}, {true}}), -1), Error);
}

}  // namespace
}  // namespace lcagent::agent

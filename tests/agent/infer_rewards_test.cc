#include "agent/infer_rewards.h"

#include <gtest/gtest.h>

namespace lcagent::agent {
namespace {

// An episode of `actions` actions whose observation t shows the captions `true_at[t]` (indices
// into AllCaptions()); the env reward after `reward_step` actions (0: none).
Episode EpisodeShowing(const std::vector<std::vector<int>>& true_at, int reward_step) {
  Episode e;
  e.cells.assign(true_at.size() - 1, 0);
  e.states.resize(true_at.size());
  for (const auto& captions : true_at) {
    CaptionTruth t{};
    for (int c : captions) t[c] = true;
    e.truth.push_back(t);
  }
  e.reward_step = reward_step;
  return e;
}

SubgoalSet TwoSubgoals() {
  SubgoalSet s;
  s.captions = {AllCaptions()[1], AllCaptions()[3]};
  return s;
}

TEST(InferRewardsTest, OracleRewardsFirstDetectionsAndCountsWhatWasMissed) {
  // Episode 0: sub-goal 0 first holds at o_2, sub-goal 1 never. Episode 1: the env reward after 3
  // actions, sub-goal 1 at o_1.
  const std::vector<Episode> episodes = {EpisodeShowing({{}, {}, {1}, {1}}, 0),
                                         EpisodeShowing({{}, {3}, {3}, {}}, 3)};
  const InferOutcome o = InferRewards(episodes, TwoSubgoals(), {RewardSource::kOracle, false});
  EXPECT_EQ(o.episodes, 2);
  EXPECT_EQ(o.env_steps, 6);
  EXPECT_EQ(o.env_rewards, 1);
  EXPECT_EQ(o.subgoal_rewards, 2);
  EXPECT_EQ(o.subgoal_rewards_true, 2);  // the oracle is the annotator
  EXPECT_EQ(o.subgoal_missed, 0);
  EXPECT_EQ(o.rewards_per_subgoal.at(CaptionText(AllCaptions()[1])), 1);
  EXPECT_EQ(o.rewards_per_subgoal.at(CaptionText(AllCaptions()[3])), 1);
  ASSERT_EQ(o.prefixes.size(), 3u);
  EXPECT_EQ(o.prefixes[0].episode, 0u);
  EXPECT_EQ(o.prefixes[0].length, 2);
  EXPECT_EQ(o.prefixes[0].source, 1);  // sub-goal 0
  EXPECT_EQ(o.prefixes[1].episode, 1u);
  EXPECT_EQ(o.prefixes[1].length, 1);
  EXPECT_EQ(o.prefixes[1].source, 2);  // sub-goal 1
  EXPECT_EQ(o.prefixes[2].length, 3);
  EXPECT_EQ(o.prefixes[2].source, 0);  // the env reward
}

TEST(InferRewardsTest, PlanOrderLeavesOutOfOrderSubgoalsAsMissed) {
  // Sub-goal 1 holds before sub-goal 0 ever does: in plan order it earns nothing and is missed.
  const std::vector<Episode> episodes = {EpisodeShowing({{}, {3}, {3}}, 0)};
  const InferOutcome any = InferRewards(episodes, TwoSubgoals(), {RewardSource::kOracle, false});
  EXPECT_EQ(any.subgoal_rewards, 1);
  EXPECT_EQ(any.subgoal_missed, 0);
  const InferOutcome ordered = InferRewards(episodes, TwoSubgoals(), {RewardSource::kOracle, true});
  EXPECT_EQ(ordered.subgoal_rewards, 0);
  EXPECT_EQ(ordered.subgoal_missed, 1);
  EXPECT_TRUE(ordered.prefixes.empty());
}

TEST(InferRewardsTest, EnvRewardOnlyNeverCountsSubgoals) {
  const std::vector<Episode> episodes = {EpisodeShowing({{}, {1}, {1, 3}}, 2)};
  const InferOutcome o = InferRewards(episodes, TwoSubgoals(), {RewardSource::kEnv, false});
  EXPECT_EQ(o.subgoal_rewards, 0);
  EXPECT_EQ(o.subgoal_missed, 0);
  EXPECT_TRUE(o.rewards_per_subgoal.empty());
  ASSERT_EQ(o.prefixes.size(), 1u);
  EXPECT_EQ(o.prefixes[0].length, 2);
  EXPECT_EQ(o.prefixes[0].source, 0);
}

TEST(InferRewardsTest, ASubgoalTrueFromTheStartIsNeitherRewardedNorMissed) {
  const std::vector<Episode> episodes = {EpisodeShowing({{1}, {1}, {1}}, 0)};
  const InferOutcome o = InferRewards(episodes, TwoSubgoals(), {RewardSource::kOracle, false});
  EXPECT_EQ(o.subgoal_rewards, 0);
  EXPECT_EQ(o.subgoal_missed, 0);
}

TEST(InferRewardsTest, BcDecision) {
  EXPECT_TRUE(BcHasWork(10, 5));
  EXPECT_FALSE(BcHasWork(0, 5));
  EXPECT_FALSE(BcHasWork(10, 0));
}

}  // namespace
}  // namespace lcagent::agent

// A checkpoint's state.json read back for --resume (agent/checkpoint_state.h): the counters of
// every form the runs have written, and a damaged or crafted file refused by key, never a JSON
// library exception (which the loop would not report as a bad file) or a counter that breaks it.
#include "agent/checkpoint_state.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "core/error.h"
#include "error_of.h"

namespace lcagent::agent {
namespace {

using ::testing::ElementsAre;
using ::testing::HasSubstr;
using testing::ErrorOf;

TEST(CheckpointStateTest, ReadsEveryFormTheRunsWrote) {
  const nlohmann::json now = {{"round", 3}, {"goal_episodes", {10, 12}}, {"next_reset", 1500}, {"resets", 1},
                              {"rewards_per_subgoal", {{"The robot is grasping the red object", 4}}}, {"wall_s", 2.5}};
  const CheckpointCounters c = ParseCheckpointState(now, {2, 1000}, "state.json");
  EXPECT_EQ(c.round, 3);
  EXPECT_THAT(c.goal_episodes, ElementsAre(10, 12));
  EXPECT_EQ(c.next_reset, 1500);
  EXPECT_EQ(c.resets, 1);
  EXPECT_EQ(c.rewards_per_subgoal.at("The robot is grasping the red object"), 4);
  // A skill run before goal_episodes; a task run before per-goal counters and resets.
  EXPECT_THAT(ParseCheckpointState({{"round", 1}, {"skill_episodes", {5, 6, 7}}}, {3, 0}, "s").goal_episodes,
              ElementsAre(5, 6, 7));
  const CheckpointCounters old = ParseCheckpointState({{"round", 2}, {"episodes", 40}}, {1, 0}, "s");
  EXPECT_THAT(old.goal_episodes, ElementsAre(40));
  EXPECT_EQ(old.next_reset, 0);
  EXPECT_EQ(old.resets, 0);
}

// Each crafted field is an lcagent::Error naming the file and the key.
TEST(CheckpointStateTest, ACraftedStateIsRefusedNamingTheKey) {
  const std::string where = "run/checkpoints/round_000003/state.json";
  auto error = [&](const nlohmann::json& state, CheckpointExpectation expect = {1, 0}) {
    return ErrorOf([&] { ParseCheckpointState(state, expect, where); });
  };
  EXPECT_THAT(error(nlohmann::json::array()), HasSubstr(where + ": must be a JSON object"));
  EXPECT_THAT(error({{"episodes", 3}}), HasSubstr("no \"round\""));
  EXPECT_THAT(error({{"round", "3"}, {"episodes", 3}}), HasSubstr("\"round\" must be a whole number"));
  EXPECT_THAT(error({{"round", 3}, {"episodes", -1}}), HasSubstr("\"episodes\" must be a whole number"));
  EXPECT_THAT(error({{"round", 3}, {"goal_episodes", {1.5}}}), HasSubstr("\"goal_episodes[0]\""));
  EXPECT_THAT(error({{"round", 3}, {"goal_episodes", 7}}), HasSubstr("must be a list of counts"));
  EXPECT_THAT(error({{"round", 3}}), HasSubstr("no \"goal_episodes\""));
  EXPECT_THAT(error({{"round", 3}, {"goal_episodes", {1, 2}}}), HasSubstr("counts episodes of 2 goals, the config lists 1"));
  EXPECT_THAT(error({{"round", 1e10}, {"episodes", 3}}), HasSubstr("\"round\""));
  EXPECT_THAT(error({{"round", 3}, {"episodes", 3}, {"rewards_per_subgoal", {{"x", "many"}}}}),
              HasSubstr("\"rewards_per_subgoal.x\""));
  EXPECT_THAT(error({{"round", 3}, {"episodes", 3}, {"resets", true}}), HasSubstr("\"resets\""));
  // A next_reset of 0 with re-initialisations on would never advance: the loop that moves it on
  // (next_reset *= growth until it passes the buffer) would spin for ever.
  EXPECT_THAT(error({{"round", 3}, {"episodes", 3}, {"next_reset", 0}}, {1, 1000}),
              HasSubstr("\"next_reset\" 0 with re-initialisations on"));
}

}  // namespace
}  // namespace lcagent::agent

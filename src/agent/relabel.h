// Infer-phase relabelling: which prefixes of an episode become behavioural-cloning data.
//
// Time indexing (one episode of T actions):
//   o_0 (reset) -a_0-> o_1 -a_1-> ... -a_{T-1}-> o_T
// A sub-goal first detected in o_t (t >= 1) rewards the prefix of t samples (s_0,a_0) .. (s_{t-1},a_{t-1}),
// the actions that led to it (paper, section 5.1). The environment reward after action t-1 rewards
// the same t-sample prefix. Pure functions: no torch, no MuJoCo.
#pragma once

#include <vector>

namespace lcagent::agent {

// One reward found in an episode.
struct PrefixReward {
  int length = 0;     // samples of the prefix (= observation index t of the detection)
  int subgoal = -1;   // index into the plan's sub-goals, or -1 for the environment reward
};

// Every reward of one episode: for each sub-goal g, its first detection at t >= 1 (detections[t][g],
// t = 0 .. T, one row per observation); plus the environment reward after `reward_step` actions
// (0: none). A sub-goal already true in o_0 earns nothing (no action led to it). Ordered by
// length, then sub-goal (-1 first). Throws lcagent::Error on ragged rows or a reward_step > T.
// With `plan_order`, sub-goal g counts only at or after the step that credited g-1 (sub-goal 0 from
// t = 1), and once one is never reached the later ones earn nothing: "green on red" before "red on
// blue" is a dead end of Triple Stack's plan, not progress (the paper credits any order).
std::vector<PrefixReward> FindRewards(const std::vector<std::vector<bool>>& detections, int reward_step,
                                      bool plan_order = false);

// The prefixes added to the task buffer: one per distinct length of `rewards`, which must be in
// FindRewards' order, each credited to the first reward of its length (so the env reward wins over
// a sub-goal of the same length).
std::vector<PrefixReward> RewardedPrefixes(const std::vector<PrefixReward>& rewards);

}  // namespace lcagent::agent

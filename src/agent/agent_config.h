// Settings of one Collect & Infer run (`lcagent train`), saved as RUN/config.json.
#pragma once

#include <cstdint>
#include <string>

#include <nlohmann/json_fwd.hpp>

#include "agent/subgoal_rewards.h"
#include "env/stack_env.h"
#include "planner/planner_registry.h"
#include "policy/bc_trainer.h"
#include "policy/policy_actor.h"
#include "policy/policy_net.h"

namespace lcagent::agent {

// BC settings of the agent: Adam at 3e-3 (1e-3 reached 49-62% greedy grasp success in 4,000 env
// steps where 3e-3 reached 78-86%, oracle rewards, seed 3), each minibatch in two parts computed on
// two threads (the actors are idle during sync BC, so both cores work: `lcagent bench train`
// measured 14.4k BC samples/s against 10.2k with one part; Adam, clipping and the draw stay serial).
inline policy::BcConfig AgentBcDefaults() {
  policy::BcConfig c;
  c.learning_rate = 3e-3;
  c.shards = 2;
  return c;
}

// Exploration of the agent's actors: temperature 0.5 (1.0 left the sampled policy as noisy as the
// prefixes it was cloned from: with the env reward, stack red on blue, seed 0, greedy success at
// 20k env steps 0.64 at temperature 1, 0.68 at 0.5; with the masked held blob 0.93 at 0.5).
inline policy::ActConfig AgentActDefaults() {
  policy::ActConfig a;
  a.temperature = 0.5;
  return a;
}

// Everything a run depends on; the same config and seed give the same curve on the same machine.
struct AgentConfig {
  std::string task;                         // the instruction, e.g. "Stack the red object on the blue object"
  RewardSource rewards = RewardSource::kVlm;
  uint64_t seed = 0;                        // training episodes, policy init and BC batches derive from it
  int64_t max_env_steps = 20000;            // training env steps (evaluation steps are not counted)
  int episodes_per_round = 100;             // N of the paper (1000 there), episodes per Collect
  int actors = 2;                           // actor threads
  int bc_steps = 32;                        // BC minibatch steps after each round
  // BC weight of prefix sample t: decay^(length - 1 - t); 1 is the paper's plain prefix. At 0.5 the
  // exploration before a reward counts less than the action that earned it (stack red on blue, seed
  // 0, temperature 0.5: the baseline reached 90% at 7.8k env steps instead of >20k; ours 14.4k).
  double prefix_decay = 0.5;
  // BC minibatches draw each reward source (the env reward, each sub-goal) equally often; without it
  // the frequent grasp rewards crowd out the task's own (ours reached 90% at 8.1k instead of 14.4k).
  bool balance_rewards = true;
  // With balance_rewards: the env reward's share of the BC minibatches once there are env rewards,
  // the sub-goals sharing the rest (0: an equal share with each sub-goal; before the first env
  // reward the sub-goals have it all). At 0.5 ours reached Triple Stack's 50% at 8.9k env steps (3
  // seeds) instead of 13.8k with equal shares, where the plan's order (taught by 4 of 5 sources)
  // fought the env successes' orders. At 0.8, stack red on blue (6 seeds): 90% at 4.7k env steps
  // against 8.4k at 0.5 and 5.4k at 0.9: the sub-goals' grasp prefixes help until the env successes
  // come, after which placing, which only those successes teach, needs most of each minibatch.
  double env_reward_share = 0.8;
  // Sub-goals earn rewards only in the plan's order (relabel.h FindRewards); false: any order (paper).
  bool plan_order = false;
  bool async_bc = false;                    // BC runs while the actors collect the next round (one round of lag)
  int learner_threads = 1;                  // torch threads for BC (more fight the OS for 2 cores: measured slower)
  int eval_episodes = 100;                  // greedy episodes per evaluation, on fixed seeds
  uint64_t eval_seed = 1000003;             // evaluation episode k resets with DeriveSeed(eval_seed, k)
  double target_success = 0;                // stop once the greedy success rate reaches this (0: never)
  std::string vlm_dir;                      // VLM model directory; "" = the embedded default
  policy::PolicyConfig policy;
  policy::BcConfig bc = AgentBcDefaults();
  policy::ActConfig act = AgentActDefaults();  // exploration while collecting
  PlannerOptions planner;                   // the sub-goal planner (default: template)
  StackEnvConfig env;
};

// The JSON form (every field); the inverse rejects unknown keys, naming `source` and the key.
nlohmann::json AgentConfigToJson(const AgentConfig& c);
AgentConfig AgentConfigFromJson(const nlohmann::json& j, const std::string& source);

// The VLM directory a config uses: vlm_dir, or assets/models/vlm.
std::string ResolvedVlmDir(const AgentConfig& c);

}  // namespace lcagent::agent

// Settings of one Collect & Infer run (`lcagent train`), saved as RUN/config.json.
#pragma once

#include <cstdint>
#include <string>

#include <nlohmann/json_fwd.hpp>

#include "agent/subgoal_rewards.h"
#include "core/config_fields.h"
#include "env/stack_env.h"
#include "planner/planner_registry.h"
#include "policy/policy_config.h"

namespace lcagent::agent {

// BC settings of the agent: Adam at 3e-3 (learnt grasping faster than 1e-3), each minibatch in two
// parts computed on two threads (the actors are idle during sync BC, so both cores work; Adam,
// clipping and the draw stay serial). Measured figures: README.
inline policy::BcConfig AgentBcDefaults() {
  policy::BcConfig c;
  c.learning_rate = 3e-3;
  c.shards = 2;
  return c;
}

// Exploration of the agent's actors: temperature 0.5 (1.0 left the sampled policy as noisy as the
// prefixes it was cloned from). Measured figures: README.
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
  // exploration before a reward counts less than the action that earned it (README: measured).
  double prefix_decay = 0.5;
  // BC minibatches draw each reward source (the env reward, each sub-goal) equally often; without it
  // the frequent grasp rewards crowd out the task's own (README: measured).
  bool balance_rewards = true;
  // With balance_rewards: the env reward's share of the BC minibatches once there are env rewards,
  // the sub-goals sharing the rest (0: an equal share with each sub-goal; before the first env
  // reward the sub-goals have it all). High because placing, which only the env successes teach,
  // needs most of each minibatch once they come (README: measured shares).
  double env_reward_share = 0.8;
  // Sub-goals earn rewards only in the plan's order (relabel.h FindRewards); false: any order (paper).
  bool plan_order = false;
  // BC augmentation (policy/scene_symmetry.h): each minibatch sample turned by a random rotation or
  // reflection of the square basket (bc_symmetry) and shifted by up to bc_shift cells along each
  // axis, the action with it. Off by default: it changes what BC learns from (paper-regime.md:
  // measured).
  bool bc_symmetry = false;
  int bc_shift = 0;
  bool async_bc = false;                    // BC runs while the actors collect the next round (one round of lag)
  int learner_threads = 1;                  // torch threads for BC (more fight the OS for 2 cores: measured slower)
  int eval_episodes = 100;                  // greedy episodes per evaluation, on fixed seeds
  // Evaluate after every K-th round (round 0 and the last round always): the rounds between record
  // no success (NaN) and cost no evaluation. Evaluation does not feed learning, so K leaves every
  // other metrics.csv column as it is; it coarsens "env steps to a target" to K rounds.
  int eval_every = 1;
  uint64_t eval_seed = 1000003;             // evaluation episode k resets with DeriveSeed(eval_seed, k)
  double target_success = 0;                // stop once the greedy success rate reaches this (0: never)
  std::string vlm_dir;                      // VLM model directory; "" = the embedded default
  // The lifelong store (store/lifelong_store.h): every training episode is appended to it, and a
  // new run first extracts from it what its sub-goals and its task's env reward find there.
  std::string store;                        // store directory; "" = none
  bool reuse = true;                        // extract from the store at the start (when it holds episodes)
  bool store_images = false;                // also keep both camera images of every observation
  int reuse_bc_steps = 400;                 // BC steps on the extracted buffer before round 0's evaluation
  policy::PolicyConfig policy;
  policy::BcConfig bc = AgentBcDefaults();
  policy::ActConfig act = AgentActDefaults();  // exploration while collecting
  PlannerOptions planner;                   // the sub-goal planner (default: template)
  StackEnvConfig env;
};

// The field list of AgentConfig (core/config_fields.h): the keys of RUN/config.json.
template <class V>
void VisitFields(AgentConfig& c, V&& v) {
  v("task", c.task, "the instruction, e.g. \"Stack the red object on the blue object\"");
  v("rewards", c.rewards, "vlm (ours), env (env reward only: the baseline) or oracle (annotator)");
  v("seed", c.seed, "seed of the run");
  v("max_env_steps", c.max_env_steps, "training env steps (evaluation steps are not counted)");
  v("episodes_per_round", c.episodes_per_round, "episodes collected between BC phases (paper: 1000)");
  v("actors", c.actors, "actor threads");
  v("bc_steps", c.bc_steps, "BC minibatch steps per round");
  v("prefix_decay", c.prefix_decay, "BC weight of a rewarded prefix's samples: decay^(steps before the reward)");
  v("balance_rewards", c.balance_rewards, "BC minibatches draw each reward source equally often");
  v("env_reward_share", c.env_reward_share, "with balance_rewards: the env reward's share of each BC minibatch");
  v("plan_order", c.plan_order, "sub-goals earn rewards only in the plan's order");
  v("bc_symmetry", c.bc_symmetry, "BC samples turned by a random rotation or reflection of the basket");
  v("bc_shift", c.bc_shift, "BC samples shifted by up to this many cells along x and y");
  v("async_bc", c.async_bc, "BC while the actors collect the next round");
  v("learner_threads", c.learner_threads, "torch threads for BC");
  v("eval_episodes", c.eval_episodes, "greedy evaluation episodes per round (fixed seeds)");
  v("eval_every", c.eval_every, "evaluate after every K-th round (and round 0 and the last)");
  v("eval_seed", c.eval_seed, "evaluation episode k resets with DeriveSeed(eval_seed, k)");
  v("target_success", c.target_success, "stop once the greedy success rate reaches this (0: never)");
  v("vlm_dir", c.vlm_dir, "VLM model directory; empty: the embedded default");
  v("store", c.store, "lifelong store directory every episode is appended to; empty: none");
  v("reuse", c.reuse, "extract from the store at the start of the run (when it holds episodes)");
  v("store_images", c.store_images, "keep both camera images of every observation in the store");
  v("reuse_bc_steps", c.reuse_bc_steps, "BC steps on the extracted buffer before round 0's evaluation");
  v("policy", c.policy, "policy architecture");
  v("bc", c.bc, "BC hyper-parameters");
  v("act", c.act, "exploration while collecting");
  v("planner", c.planner, "the sub-goal planner");
  v("env", c.env, "scene and episode settings");
}

// The JSON form (every field); the inverse rejects unknown keys, naming `source` and the key.
nlohmann::json AgentConfigToJson(const AgentConfig& c);
AgentConfig AgentConfigFromJson(const nlohmann::json& j, const std::string& source);

// The VLM directory a config uses: vlm_dir (a path or a shipped name, vlm/shipped_vlms.h), or the
// embedded assets/models/vlm.
std::string ResolvedVlmDir(const AgentConfig& c);

}  // namespace lcagent::agent

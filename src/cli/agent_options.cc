#include "cli/agent_options.h"

#include <cmath>
#include <iterator>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "cli/config_flags.h"
#include "policy/policy_config.h"
#include "vlm/shipped_vlms.h"

namespace lcagent::cli {

std::string Percent(double v) { return std::isnan(v) ? "-" : fmt::format("{:.0f}%", 100 * v); }

void AddAgentOptions(CLI::App& sub, agent::AgentConfig& c, bool task_flags) {
  sub.add_option("--actors", c.actors, "Actor threads")->capture_default_str()->check(CLI::PositiveNumber);
  sub.add_option("--episodes-per-round", c.episodes_per_round, "Episodes collected between BC phases (paper: 1000)")
      ->capture_default_str()->check(CLI::PositiveNumber);
  sub.add_option("--bc-steps", c.bc_steps, "BC minibatch steps per round")->capture_default_str();
  sub.add_option("--prefix-decay", c.prefix_decay,
                 "BC weight of a rewarded prefix's samples: decay^(steps before the reward); 1 = the paper's plain prefix")
      ->capture_default_str()->check(CLI::Range(0.0, 1.0));
  sub.add_option("--balance-rewards", c.balance_rewards,
                 "BC minibatches draw each reward source (the env reward, each sub-goal) equally often")
      ->capture_default_str();
  AddBcAugmentOptions(sub, c.bc_symmetry, c.bc_shift);
  if (task_flags) {
    sub.add_option("--env-share", c.env_reward_share,
                   "With --balance-rewards: the env reward's share of each BC minibatch, the sub-goals sharing the rest (0: equal shares)")
        ->capture_default_str()->check(CLI::Range(0.0, 0.99));
    sub.add_option("--plan-order", c.plan_order,
                   "Sub-goals earn rewards only in the plan's order (false: any order, as in the paper)")
        ->capture_default_str();
    sub.add_option("--async-bc", c.async_bc, "BC while the actors collect the next round (actors lag one round)")
        ->capture_default_str();
  }
  sub.add_option("--learner-threads", c.learner_threads, "Torch threads for BC")->capture_default_str()->check(CLI::PositiveNumber);
  sub.add_option("--bc-shards", c.bc.shards, "BC minibatch parts computed on parallel threads (summed in order: the numbers depend on this, not on timing)")
      ->capture_default_str()->check(CLI::Range(1, 64));
  sub.add_option("--batch", c.bc.batch_size, "BC minibatch size")->capture_default_str()->check(CLI::PositiveNumber);
  sub.add_option("--lr", c.bc.learning_rate, "BC Adam learning rate")->capture_default_str();
  sub.add_option("--epsilon", c.act.epsilon, "Exploration: share of uniform random actions")->capture_default_str();
  sub.add_option("--temperature", c.act.temperature, "Exploration: softmax temperature")->capture_default_str();
  sub.add_option("--grid", c.policy.grid, "K of the K x K action grid")->capture_default_str();
  AddPolicyHeadOptions(sub, c.policy);
  sub.add_option("--eval-episodes", c.eval_episodes, "Greedy evaluation episodes per round (fixed seeds)")
      ->capture_default_str()->check(CLI::PositiveNumber);
  sub.add_option("--eval-every", c.eval_every,
                 "Evaluate after every K-th round only (round 0 and the last always); rows between have no "
                 "success figures, the rest of the run is unchanged")
      ->capture_default_str()->check(CLI::PositiveNumber);
  sub.add_option("--target-success", c.target_success, "Stop once the greedy success rate reaches this (0: never)")
      ->capture_default_str();
  sub.add_option("--vlm", c.vlm_dir, "VLM model directory, or a shipped one by name (" + vlm::ShippedVlmNames() + "; default: embedded)");
  if (task_flags) {
    AddFieldFlag(sub, c.planner, "backend", "--planner")->capture_default_str();
    AddFieldFlag(sub, c.planner, "model", "--planner-model");
  }
  AddFieldFlag(sub, c, "store_images", "--store-images")->capture_default_str();
  AddFieldFlag(sub, c, "reuse_bc_steps", "--reuse-bc-steps")->capture_default_str()->check(CLI::NonNegativeNumber);
  sub.add_option("--seed", c.seed, "Seed of the run")->capture_default_str();
}

void AddBcAugmentOptions(CLI::App& sub, bool& symmetry, int& shift) {
  sub.add_option("--bc-symmetry", symmetry,
                 "Augment BC: turn each sample by a random one of the basket's 8 rotations and reflections, the action with it")
      ->capture_default_str();
  sub.add_option("--bc-shift", shift, "Augment BC: shift each sample and its action by up to this many cells along x and y")
      ->capture_default_str()->check(CLI::NonNegativeNumber);
}

void AddPolicyHeadOptions(CLI::App& sub, policy::PolicyConfig& p) {
  AddFieldFlag(sub, p, "head", "--policy-head")
      ->capture_default_str()
      ->check(CLI::IsMember(std::vector<std::string>(std::begin(policy::kPolicyHeads), std::end(policy::kPolicyHeads))));
  AddFieldFlag(sub, p, "components", "--mixture-components")->capture_default_str()->check(CLI::Range(1, 16));
  AddFieldFlag(sub, p, "type_init", "--type-init")->capture_default_str()->check(CLI::Range(0.0, 10.0));
}

CLI::Option* AddReuseOption(CLI::App& sub, bool& reuse, const char* help) {
  return sub.add_option_function<std::string>(
                "--reuse", [&reuse](const std::string& v) { reuse = v == "on"; }, help)
      ->check(CLI::IsMember({"on", "off"}))
      ->default_str("on");
}

}  // namespace lcagent::cli

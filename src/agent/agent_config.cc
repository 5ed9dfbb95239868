#include "agent/agent_config.h"

#include <set>

#include <nlohmann/json.hpp>

#include "core/assets.h"
#include "core/error.h"

namespace lcagent::agent {
namespace {

using nlohmann::json;

// Reads the keys of `j` into fields, refusing keys nobody asked for.
class KeyReader {
 public:
  KeyReader(const json& j, std::string where) : j_(j), where_(std::move(where)) {
    if (!j_.is_object()) throw Error(where_ + ": expected a JSON object");
  }
  template <typename T>
  void Read(const char* key, T& field) {
    seen_.insert(key);
    if (!j_.contains(key)) return;
    try {
      field = j_.at(key).get<T>();
    } catch (const json::exception& e) {
      throw Error(where_ + ": key '" + key + "' has the wrong type (" + e.what() + ")");
    }
  }
  const json* Sub(const char* key) {
    seen_.insert(key);
    return j_.contains(key) ? &j_.at(key) : nullptr;
  }
  void Finish() const {
    for (const auto& [k, v] : j_.items()) {
      if (!seen_.count(k)) throw Error(where_ + ": unknown key '" + k + "'");
    }
  }

 private:
  const json& j_;
  std::string where_;
  std::set<std::string> seen_;
};

json EnvToJson(const StackEnvConfig& e) {
  return {{"workspace_half", e.workspace_half}, {"spawn_half", e.spawn_half},
          {"min_spawn_distance", e.min_spawn_distance}, {"horizon", e.horizon},
          {"rest_height", e.rest_height}, {"max_settle_steps", e.max_settle_steps}};
}

}  // namespace

json AgentConfigToJson(const AgentConfig& c) {
  return {{"task", c.task},
          {"rewards", RewardSourceName(c.rewards)},
          {"seed", c.seed},
          {"max_env_steps", c.max_env_steps},
          {"episodes_per_round", c.episodes_per_round},
          {"actors", c.actors},
          {"bc_steps", c.bc_steps},
          {"prefix_decay", c.prefix_decay},
          {"balance_rewards", c.balance_rewards},
          {"plan_order", c.plan_order},
          {"env_reward_share", c.env_reward_share},
          {"async_bc", c.async_bc},
          {"learner_threads", c.learner_threads},
          {"eval_episodes", c.eval_episodes},
          {"eval_seed", c.eval_seed},
          {"target_success", c.target_success},
          {"vlm_dir", c.vlm_dir},
          {"policy", policy::PolicyConfigToJson(c.policy)},
          {"bc", {{"learning_rate", c.bc.learning_rate}, {"weight_decay", c.bc.weight_decay},
                  {"batch_size", c.bc.batch_size}, {"grad_clip", c.bc.grad_clip}, {"shards", c.bc.shards}}},
          {"act", {{"temperature", c.act.temperature}, {"epsilon", c.act.epsilon}}},
          {"planner", {{"backend", c.planner.backend}, {"model_dir", c.planner.model_dir},
                       {"url", c.planner.url}, {"api", c.planner.api}, {"api_model", c.planner.api_model}}},
          {"env", EnvToJson(c.env)}};
}

AgentConfig AgentConfigFromJson(const json& j, const std::string& source) {
  AgentConfig c;
  KeyReader r(j, source);
  r.Read("task", c.task);
  std::string rewards = RewardSourceName(c.rewards);
  r.Read("rewards", rewards);
  c.rewards = ParseRewardSource(rewards);
  r.Read("seed", c.seed);
  r.Read("max_env_steps", c.max_env_steps);
  r.Read("episodes_per_round", c.episodes_per_round);
  r.Read("actors", c.actors);
  r.Read("bc_steps", c.bc_steps);
  r.Read("prefix_decay", c.prefix_decay);
  r.Read("balance_rewards", c.balance_rewards);
  r.Read("plan_order", c.plan_order);
  r.Read("env_reward_share", c.env_reward_share);
  r.Read("async_bc", c.async_bc);
  r.Read("learner_threads", c.learner_threads);
  r.Read("eval_episodes", c.eval_episodes);
  r.Read("eval_seed", c.eval_seed);
  r.Read("target_success", c.target_success);
  r.Read("vlm_dir", c.vlm_dir);
  if (const json* p = r.Sub("policy")) c.policy = policy::PolicyConfigFromJson(*p, source + " [policy]");
  if (const json* b = r.Sub("bc")) {
    KeyReader br(*b, source + " [bc]");
    br.Read("learning_rate", c.bc.learning_rate);
    br.Read("weight_decay", c.bc.weight_decay);
    br.Read("batch_size", c.bc.batch_size);
    br.Read("grad_clip", c.bc.grad_clip);
    br.Read("shards", c.bc.shards);
    br.Finish();
  }
  if (const json* a = r.Sub("act")) {
    KeyReader ar(*a, source + " [act]");
    ar.Read("temperature", c.act.temperature);
    ar.Read("epsilon", c.act.epsilon);
    ar.Finish();
  }
  if (const json* p = r.Sub("planner")) {
    KeyReader pr(*p, source + " [planner]");
    pr.Read("backend", c.planner.backend);
    pr.Read("model_dir", c.planner.model_dir);
    pr.Read("url", c.planner.url);
    pr.Read("api", c.planner.api);
    pr.Read("api_model", c.planner.api_model);
    pr.Finish();
  }
  if (const json* e = r.Sub("env")) {
    KeyReader er(*e, source + " [env]");
    er.Read("workspace_half", c.env.workspace_half);
    er.Read("spawn_half", c.env.spawn_half);
    er.Read("min_spawn_distance", c.env.min_spawn_distance);
    er.Read("horizon", c.env.horizon);
    er.Read("rest_height", c.env.rest_height);
    er.Read("max_settle_steps", c.env.max_settle_steps);
    er.Finish();
  }
  r.Finish();
  return c;
}

std::string ResolvedVlmDir(const AgentConfig& c) {
  return c.vlm_dir.empty() ? AssetDir() + "/models/vlm" : c.vlm_dir;
}

}  // namespace lcagent::agent

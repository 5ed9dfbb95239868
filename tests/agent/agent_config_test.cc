// The run config's field lists: every field of every nested struct survives config.json and TOML.
#include "agent/agent_config.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <sstream>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/config_json.h"
#include "core/config_toml.h"
#include "error_of.h"

namespace lcagent::agent {
namespace {

using ::testing::AllOf;
using ::testing::HasSubstr;
using lcagent::testing::ErrorOf;

// Sets every listed field, nested ones included, to a value other than its current one.
struct Perturb {
  int i = 0;
  template <class T>
  void operator()(const char*, T& f, const char*, FieldOpts = {}) {
    ++i;
    if constexpr (kHasFields<T>) {
      VisitFields(f, Perturb{});
    } else if constexpr (std::is_same_v<T, bool>) {
      f = !f;
    } else if constexpr (std::is_enum_v<T>) {
      f = static_cast<T>(static_cast<int>(f) + 1);
    } else if constexpr (std::is_integral_v<T>) {
      f = static_cast<T>(f + i);
    } else if constexpr (std::is_floating_point_v<T>) {
      f += 0.125 * i;
    } else {
      f += "-x" + std::to_string(i);
    }
  }
};

// "path=value" for every listed leaf field, written independently of the JSON and TOML adapters.
struct Flatten {
  std::string prefix;
  std::vector<std::string>* out;
  template <class T>
  void operator()(const char* key, T& f, const char*, FieldOpts = {}) {
    const std::string path = prefix + key;
    if constexpr (kHasFields<T>) {
      VisitFields(f, Flatten{path + ".", out});
    } else if constexpr (std::is_enum_v<T>) {
      out->push_back(path + "=" + std::to_string(static_cast<int>(f)));
    } else {
      std::ostringstream s;
      s.precision(17);
      s << f;
      out->push_back(path + "=" + s.str());
    }
  }
};

std::vector<std::string> Flat(const AgentConfig& c) {
  std::vector<std::string> out;
  VisitConstFields(c, Flatten{"", &out});
  return out;
}

// Every field different from its default, and still a valid config.
AgentConfig NonDefault() {
  AgentConfig c;
  VisitFields(c, Perturb{});
  c.policy.width = 96;  // heads must divide width
  c.policy.heads = 3;
  c.policy.head = "grid";  // a valid name (the other head)
  return c;
}

// Leaves of a JSON object tree.
size_t JsonLeaves(const nlohmann::json& j) {
  if (!j.is_object()) return 1;
  size_t n = 0;
  for (const auto& item : j.items()) n += JsonLeaves(item.value());
  return n;
}

TEST(AgentConfigFields, EveryStructListsEachOfItsFields) {
  // A new field must be added to its struct's VisitFields, and then to these counts, deliberately.
  EXPECT_EQ(FieldCount<AgentConfig>(), 29u);
  EXPECT_EQ(FieldCount<policy::PolicyConfig>(), 11u);
  EXPECT_EQ(FieldCount<policy::BcConfig>(), 5u);
  EXPECT_EQ(FieldCount<policy::ActConfig>(), 3u);
  EXPECT_EQ(FieldCount<PlannerOptions>(), 11u);
  EXPECT_EQ(FieldCount<StackEnvConfig>(), 10u);
  EXPECT_EQ(FieldCount<OnTopRule>(), 2u);
}

TEST(AgentConfigFields, EveryFieldSurvivesConfigJson) {
  const AgentConfig c = NonDefault();
  const std::vector<std::string> flat = Flat(c), defaults = Flat(AgentConfig{});
  ASSERT_EQ(flat.size(), 24u + 11u + 5u + 3u + 11u + 9u + 2u);
  for (size_t i = 0; i < flat.size(); ++i) EXPECT_NE(flat[i], defaults[i]) << "not perturbed: " << flat[i];
  const nlohmann::json j = AgentConfigToJson(c);
  EXPECT_EQ(JsonLeaves(j), flat.size());  // config.json holds every field
  EXPECT_EQ(Flat(AgentConfigFromJson(nlohmann::json::parse(j.dump(2)), "config.json")), flat);
}

TEST(AgentConfigFields, EveryFieldSurvivesToml) {
  const AgentConfig c = NonDefault();
  std::ostringstream text;
  text << FieldsToToml(c);
  AgentConfig back;
  FieldsFromToml(toml::parse(text.str()), back, "run.toml");
  EXPECT_EQ(Flat(back), Flat(c)) << text.str();
}

TEST(AgentConfigFields, LoadsAConfigJsonWrittenBeforeTheFieldLists) {
  // What AgentConfigToJson wrote before every field was listed (a run dir to resume).
  const nlohmann::json old = nlohmann::json::parse(R"({
    "act": {"epsilon": 0.1, "temperature": 0.5}, "actors": 2, "async_bc": false, "balance_rewards": true,
    "bc": {"batch_size": 256, "grad_clip": 1.0, "learning_rate": 0.003, "shards": 2, "weight_decay": 0.0},
    "bc_steps": 32, "env": {"horizon": 10, "max_settle_steps": 400, "min_spawn_distance": 0.075,
    "rest_height": 0.16, "spawn_half": 0.12, "workspace_half": 0.17}, "env_reward_share": 0.8,
    "episodes_per_round": 100, "eval_episodes": 100, "eval_seed": 1000003, "learner_threads": 1,
    "max_env_steps": 20000, "plan_order": false,
    "planner": {"api": "completions", "api_model": "", "backend": "t5", "model_dir": "/models/flan-t5",
    "url": "http://127.0.0.1:8080/v1"},
    "policy": {"fourier_bands": 8, "free_map": false, "goal_dim": 128, "grid": 32, "heads": 4, "layers": 2,
    "width": 64, "workspace_half": 0.17}, "prefix_decay": 0.5, "rewards": "env", "seed": 5,
    "target_success": 0.0, "task": "Stack the red object on the blue object", "vlm_dir": ""})");
  AgentConfig expected;
  expected.task = "Stack the red object on the blue object";
  expected.rewards = RewardSource::kEnv;
  expected.seed = 5;
  expected.planner.backend = "t5";
  expected.planner.model_dir = "/models/flan-t5";
  const AgentConfig c = AgentConfigFromJson(old, "old/config.json");
  EXPECT_EQ(Flat(c), Flat(expected));
  EXPECT_EQ(AgentConfigToJson(c)["planner"]["model"], "/models/flan-t5");  // written under the one name
  EXPECT_FALSE(AgentConfigToJson(c)["planner"].contains("model_dir"));
}

TEST(AgentConfigFields, RefusalsNameTheSourceAndTheKey) {
  nlohmann::json j = AgentConfigToJson(AgentConfig{});
  j["env"]["on_top"]["min_hight"] = 0.1;
  EXPECT_THAT(ErrorOf([&] { AgentConfigFromJson(j, "run/config.json"); }),
              AllOf(HasSubstr("run/config.json"), HasSubstr("unknown key \"env.on_top.min_hight\"")));
  j = AgentConfigToJson(AgentConfig{});
  j["bc"]["shards"] = "2";
  EXPECT_THAT(ErrorOf([&] { AgentConfigFromJson(j, "run/config.json"); }),
              AllOf(HasSubstr("run/config.json"), HasSubstr("\"bc.shards\" must be an integer")));
  j = AgentConfigToJson(AgentConfig{});
  j["rewards"] = "llm";
  EXPECT_THAT(ErrorOf([&] { AgentConfigFromJson(j, "run/config.json"); }),
              AllOf(HasSubstr("\"rewards\""), HasSubstr("unknown reward source 'llm'")));
  j = AgentConfigToJson(AgentConfig{});
  j["policy"]["heads"] = 5;
  EXPECT_THAT(ErrorOf([&] { AgentConfigFromJson(j, "run/config.json"); }),
              AllOf(HasSubstr("run/config.json"), HasSubstr("heads")));
}

}  // namespace
}  // namespace lcagent::agent

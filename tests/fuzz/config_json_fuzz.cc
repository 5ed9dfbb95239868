// Fuzz target: a config.json as the commands read it back (ReadJsonFile, core/files.h), into
// every config read from a file: a task run's AgentConfig (with its env, planner, policy, BC and
// acting tables; agent/agent_config.h), a skill run's SkillsConfig (skills/skills.h), a policy
// config (policy/policy_config.h, also the MPI weights' metadata) and the VLM's ClipConfig
// (vlm/clip_config.h). A config that reads must write (ToJson) to JSON that reads back the same.
#include <cstdint>

#include <nlohmann/json.hpp>

#include "agent/agent_config.h"
#include "core/files.h"
#include "fuzz_common.h"
#include "policy/policy_config.h"
#include "skills/skills.h"
#include "vlm/clip_config.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace lcagent;
  const std::string path = fuzz::ScratchFile("config.json", data, size);
  nlohmann::json j;
  try {
    j = ReadJsonFile(path);
  } catch (const Error&) {
    return 0;
  }
  fuzz::Refusing([&] {
    const nlohmann::json out = agent::AgentConfigToJson(agent::AgentConfigFromJson(j, path));
    fuzz::Check(fuzz::Must("AgentConfig reads back", [&] { return agent::AgentConfigToJson(agent::AgentConfigFromJson(out, "round trip")); }) == out,
                "AgentConfig round trip");
  });
  fuzz::Refusing([&] {
    const nlohmann::json out = skills::SkillsConfigToJson(skills::SkillsConfigFromJson(j, path));
    fuzz::Check(fuzz::Must("SkillsConfig reads back", [&] { return skills::SkillsConfigToJson(skills::SkillsConfigFromJson(out, "round trip")); }) == out,
                "SkillsConfig round trip");
  });
  fuzz::Refusing([&] {
    const nlohmann::json out = policy::PolicyConfigToJson(policy::PolicyConfigFromJson(j, path));
    fuzz::Check(fuzz::Must("PolicyConfig reads back", [&] { return policy::PolicyConfigToJson(policy::PolicyConfigFromJson(out, "round trip")); }) == out,
                "PolicyConfig round trip");
  });
  fuzz::Refusing([&] {
    const vlm::ClipConfig c = vlm::ClipConfigFromJson(j, path);
    c.Validate();
    const nlohmann::json out = vlm::ClipConfigToJson(c);
    fuzz::Check(fuzz::Must("ClipConfig reads back", [&] { return vlm::ClipConfigToJson(vlm::ClipConfigFromJson(out, "round trip")); }) == out,
                "ClipConfig round trip");
  });
  return 0;
}

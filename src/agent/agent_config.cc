#include "agent/agent_config.h"

#include <nlohmann/json.hpp>

#include "core/assets.h"
#include "core/config_json.h"
#include "core/error.h"
#include "vlm/shipped_vlms.h"

namespace lcagent::agent {

nlohmann::json AgentConfigToJson(const AgentConfig& c) { return FieldsToJson(c); }

AgentConfig AgentConfigFromJson(const nlohmann::json& j, const std::string& source) {
  AgentConfig c;
  FieldsFromJson(j, c, source);
  try {
    c.policy.Validate();
  } catch (const Error& e) {
    throw Error(source + ": " + e.what());
  }
  return c;
}

std::string ResolvedVlmDir(const AgentConfig& c) {
  return vlm::ResolveVlmDir(c.vlm_dir);
}

}  // namespace lcagent::agent

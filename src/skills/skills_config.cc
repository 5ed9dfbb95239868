// The skill list and SkillsConfig's JSON form (skills/skills.h), apart from the torch code of
// skills.cc: what a SKILLS/config.json read back goes through, so the fuzz target of the config
// readers (tests/fuzz/) drives it without libtorch.
#include <algorithm>

#include <nlohmann/json.hpp>

#include "core/config_json.h"
#include "core/error.h"
#include "core/text.h"
#include "skills/skills.h"

namespace lcagent::skills {

std::vector<Caption> ParseSkillList(const std::string& list) {
  const std::string trimmed = Trim(list);
  if (trimmed == "all") return {AllCaptions().begin(), AllCaptions().end()};
  std::vector<Caption> skills;
  size_t start = 0;
  while (start <= list.size()) {
    const size_t end = std::min(list.find(';', start), list.size());
    const std::string item = Trim(list.substr(start, end - start));
    start = end + 1;
    if (item.empty()) continue;
    const Caption c = ParseCaption(item);
    for (const Caption& s : skills) {
      if (s == c) throw Error("the skill '" + CaptionText(c) + "' is listed twice");
    }
    skills.push_back(c);
  }
  if (skills.empty()) throw Error("no skills in '" + list + "': give 'all' or captions separated by ';'");
  return skills;
}

SkillsConfig DefaultSkillsConfig() {
  SkillsConfig c;
  c.agent.task = "";
  return c;
}

nlohmann::json SkillsConfigToJson(const SkillsConfig& c) { return FieldsToJson(c); }

SkillsConfig SkillsConfigFromJson(const nlohmann::json& j, const std::string& source) {
  SkillsConfig c = DefaultSkillsConfig();
  FieldsFromJson(j, c, source);
  try {
    c.agent.policy.Validate();
    ParseSkillList(c.skills);
  } catch (const Error& e) {
    throw Error(source + ": " + e.what());
  }
  return c;
}

}  // namespace lcagent::skills

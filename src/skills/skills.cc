#include "skills/skills.h"

#include <cmath>

#include <nlohmann/json.hpp>
#include <torch/torch.h>

#include "core/config_json.h"
#include "core/error.h"
#include "core/text.h"
#include "vlm/detector.h"

namespace lcagent::skills {

using namespace lcagent::agent;  // the layer below: configs, episodes, collectors, rewards

Task SkillTask(const Caption& skill) {
  switch (skill.kind) {
    case CaptionKind::kGrasping:
      return GraspTask(skill.object);
    case CaptionKind::kOnTop:
      return StackTask(skill.object, skill.support);
  }
  throw Error("a caption kind without a skill task");
}

std::string SkillSlug(const Caption& skill) {
  const std::string object(ColorName(skill.object));
  if (skill.kind == CaptionKind::kGrasping) return "grasp_" + object;
  return object + "_on_" + std::string(ColorName(skill.support));
}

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

namespace {

torch::Tensor VocabularyEmbeddings(const vlm::Detector& detector) {
  return detector.Embed(AllCaptionTexts()).contiguous();
}

}  // namespace

std::vector<std::vector<float>> SkillGoals(const vlm::Detector& detector, const std::vector<Caption>& skills) {
  const torch::Tensor all = VocabularyEmbeddings(detector);
  torch::Tensor centred = all - all.mean(0, true);
  centred = (centred / centred.norm(2, 1, true)).contiguous();
  const int64_t d = centred.size(1);
  std::vector<std::vector<float>> goals;
  for (const Caption& c : skills) {
    const float* row = centred.data_ptr<float>() + CaptionIndex(c) * d;
    goals.emplace_back(row, row + d);
  }
  return goals;
}

double MeanCaptionCosine(const vlm::Detector& detector) {
  const torch::Tensor all = VocabularyEmbeddings(detector);
  const torch::Tensor cos = all.matmul(all.t());
  const int64_t n = all.size(0);
  return ((cos.sum() - cos.diagonal().sum()) / double(n * (n - 1))).item<double>();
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

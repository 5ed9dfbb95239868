#include "skills/skills.h"

#include <cmath>

#include <torch/torch.h>

#include "core/error.h"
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

}  // namespace lcagent::skills

// Skills (paper, section 5.3): one language-conditioned policy whose goals are the sub-goal
// captions themselves. Skill g is the caption g of the vocabulary (core/caption.h); its goal
// embedding is the VLM's text embedding of the caption, and it succeeds when the caption holds.
// A skill run (skill_run.h) learns them all at once; the scheduler (scheduler.h) chains them.
#pragma once

#include <string>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "agent/agent_config.h"
#include "core/caption.h"
#include "core/config_fields.h"
#include "core/task.h"

namespace lcagent::vlm {
class Detector;
}

namespace lcagent::skills {

using agent::AgentConfig;

// The policy's goal for each of `skills`: the VLM's text embedding of its caption minus the mean
// embedding of the whole 9-caption vocabulary, L2-normalised: what all captions share is dropped
// and every difference kept, so the goals stay apart whatever the text encoder's geometry (the
// embedded VLM's captions have a mean pairwise cosine of 0.54, and centring measured no change in
// learning at 4.7k env steps, README; another text encoder may put them closer). A
// fixed linear map of the language embedding, the same for training and scheduling, independent of
// which skills a run learns. The VLM's detections still use the raw embeddings.
std::vector<std::vector<float>> SkillGoals(const vlm::Detector& detector, const std::vector<Caption>& skills);
// Mean pairwise cosine of the raw text embeddings of the 9 captions (for the log).
double MeanCaptionCosine(const vlm::Detector& detector);

// The env task whose success is a skill's caption: grasping X -> "Grasp the X object",
// X on top of Y -> "Stack the X object on the Y object". Its success predicate is the
// annotator's truth of the caption (env/annotator.h), so it ends a skill's episode and scores it.
Task SkillTask(const Caption& skill);

// "grasp_red", "red_on_blue": file and column names.
std::string SkillSlug(const Caption& skill);

// Parses a skill list: "all" (the 9 captions, in vocabulary order) or captions in the paper's
// wording separated by ';'. Throws lcagent::Error quoting a caption it cannot parse or a repeat.
std::vector<Caption> ParseSkillList(const std::string& list);

// Settings of a skill run (`lcagent train-skills`), saved as SKILLS/config.json. Everything but
// `skills` is a task run's (agent_config.h): `agent.task` is unused, `agent.env.horizon` is each
// training and evaluation episode's step limit, `agent.eval_episodes` the greedy episodes per skill.
struct SkillsConfig {
  std::string skills = "all";  // ParseSkillList
  // A policy trained round after round on the growing buffer stopped using its goal: offline on
  // the buffer of round 21, it picked the goal's object in 41% of states and stayed there for
  // 1,500 more BC steps, while a freshly initialised one reached 95% in 300 steps (README:
  // measured). So whenever the buffer has grown by `reset_growth` since the last re-initialisation
  // (first at `reset_samples`), the policy starts again and trains `reset_bc_steps` steps on it.
  int reset_samples = 1000;
  double reset_growth = 1.5;
  int reset_bc_steps = 400;
  AgentConfig agent;
};

template <class V>
void VisitFields(SkillsConfig& c, V&& v) {
  v("skills", c.skills, "the skills: all, or captions separated by ';'");
  v("reset_samples", c.reset_samples, "buffer samples at the first re-initialisation of the policy (0: never)");
  v("reset_growth", c.reset_growth, "buffer growth factor between re-initialisations");
  v("reset_bc_steps", c.reset_bc_steps, "BC steps after a re-initialisation");
  v("agent", c.agent, "Collect & Infer settings (task unused; env.horizon: a skill episode's step limit)");
}

// The defaults of a skill run: a task run's, with the grasp-free task field blanked.
SkillsConfig DefaultSkillsConfig();

// The JSON form; the inverse rejects unknown keys, naming `source` and the key.
nlohmann::json SkillsConfigToJson(const SkillsConfig& c);
SkillsConfig SkillsConfigFromJson(const nlohmann::json& j, const std::string& source);

}  // namespace lcagent::skills

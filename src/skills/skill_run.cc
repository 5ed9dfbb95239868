#include "skills/skill_run.h"

#include <nlohmann/json.hpp>

#include "agent/round_loop.h"
#include "core/error.h"
#include "core/run_directory.h"
#include "io/sha256.h"
#include "vlm/detector.h"

namespace lcagent::skills {
namespace {

using nlohmann::json;

}  // namespace

RunKind SkillsDirectoryKind() { return {"skills directory", "lcagent train-skills"}; }

SkillRun::~SkillRun() = default;

std::unique_ptr<SkillRun> SkillRun::Build(const SkillsConfig& config, const std::string& dir, std::string run_id,
                                          agent::CollectorFactory factory) {
  const agent::AgentConfig& a = config.agent;
  agent::CheckLoopConfig(a);
  if (a.async_bc) throw Error("skill runs do not support async_bc (BC runs after each round)");
  std::unique_ptr<SkillRun> run(new SkillRun());
  run->config_ = config;
  run->skills_ = ParseSkillList(config.skills);
  auto detector = agent::LoadRunDetector(a);
  agent::GoalSet goals;
  goals.detect.captions = run->skills_;
  goals.detect.gamma = detector->gamma();
  goals.detect.text = agent::EmbedCaptions(*detector, run->skills_, a.policy.goal_dim, agent::ResolvedVlmDir(a));
  goals.infer = {a.rewards, false, true};
  goals.captions_are_goals = true;
  goals.per_goal_streams = true;
  goals.env_reward_share = 0.0;
  goals.reset_samples = config.reset_samples;
  goals.reset_growth = config.reset_growth;
  goals.reset_bc_steps = config.reset_bc_steps;
  const std::vector<std::vector<float>> embeddings = SkillGoals(*detector, run->skills_);
  run->mean_caption_cosine_ = MeanCaptionCosine(*detector);
  for (size_t g = 0; g < run->skills_.size(); ++g) {
    agent::RunGoal goal;
    goal.task = SkillTask(run->skills_[g]);
    goal.embedding = embeddings[g];
    goal.store_task = TaskText(goal.task);
    goal.slug = SkillSlug(run->skills_[g]);
    goals.goals.push_back(std::move(goal));
  }
  RunDirectory run_dir(dir, SkillsDirectoryKind());
  if (run_id.empty()) run_id = run_dir.NewRunId();
  run->loop_ = std::make_unique<agent::RoundLoop>(a, std::move(goals), std::move(detector), std::move(run_dir),
                                                  std::move(run_id), std::move(factory), false);
  run->config_.agent = run->loop_->config();
  return run;
}

std::unique_ptr<SkillRun> SkillRun::Create(const SkillsConfig& config, const std::string& dir,
                                           agent::CollectorFactory factory) {
  const RunDirectory run_dir(dir, SkillsDirectoryKind());
  run_dir.CheckNew();
  const std::string run_id = run_dir.NewRunId();
  auto run = Build(config, dir, run_id, std::move(factory));  // loads the VLM, checks the skills: fails before anything is written
  run_dir.Create();
  run_dir.WriteJson(run_file::kConfig, SkillsConfigToJson(run->config_));
  json skills = json::array();
  for (const Caption& c : run->skills_) skills.push_back({{"caption", CaptionText(c)}, {"slug", SkillSlug(c)}});
  const std::string vlm_dir = agent::ResolvedVlmDir(run->config_.agent);
  run_dir.WriteJson(run_file::kSkills, json{{"skills", skills}, {"vlm_dir", vlm_dir},
                                            {"vlm_sha256", Sha256File(vlm_dir + "/model.safetensors")}});
  run_dir.StartMetrics(run->CsvHeader());
  run_dir.WriteText(run_file::kRunId, run_id + "\n");
  return run;
}

std::unique_ptr<SkillRun> SkillRun::Resume(const std::string& dir, int64_t max_env_steps, agent::CollectorFactory factory) {
  const RunDirectory run_dir(dir, SkillsDirectoryKind());
  run_dir.CheckExisting();
  SkillsConfig config = SkillsConfigFromJson(run_dir.ReadJson(run_file::kConfig), run_dir.path(run_file::kConfig));
  if (max_env_steps > 0) config.agent.max_env_steps = max_env_steps;
  auto run = Build(config, dir, run_dir.ReadRunId(), std::move(factory));
  run->loop_->Restore();
  return run;
}

std::string SkillRun::CsvHeader() const { return agent::MetricsCsvHeader(loop_->columns()); }

agent::RoundMetrics SkillRun::Step() { return loop_->Step(); }
bool SkillRun::Finished() const { return loop_->Finished(); }
const std::vector<agent::RoundMetrics>& SkillRun::history() const { return loop_->history(); }
const std::string& SkillRun::dir() const { return loop_->dir().dir(); }
double SkillRun::session_seconds() const { return loop_->session_seconds(); }
const agent::ExtractionStats& SkillRun::extraction() const { return loop_->extraction(); }

}  // namespace lcagent::skills

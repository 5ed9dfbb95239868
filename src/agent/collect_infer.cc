#include "agent/collect_infer.h"

#include <cmath>

#include <nlohmann/json.hpp>

#include "agent/round_loop.h"
#include "core/assets.h"
#include "core/error.h"
#include "core/run_directory.h"
#include "core/task.h"
#include "planner/planner_registry.h"
#include "policy/policy_actor.h"
#include "vlm/detector.h"

namespace lcagent::agent {
namespace {

const RunKind kTaskRun{"run directory", "lcagent train"};

}  // namespace

CollectInferRun::~CollectInferRun() = default;

std::unique_ptr<CollectInferRun> CollectInferRun::Build(AgentConfig config, const std::string& dir, std::string run_id,
                                                        CollectorFactory factory, bool read_only) {
  CheckLoopConfig(config);
  const Task task = ParseTask(config.task);
  auto planner = MakePlanner(config.planner);
  const PlanResult plan = planner->Plan(config.task);
  if (plan.subgoals.empty()) throw Error("the planner gave no sub-goals for '" + config.task + "'");
  auto detector = LoadRunDetector(config);
  GoalSet goals;
  goals.detect.captions = plan.subgoals;
  goals.detect.gamma = detector->gamma();
  goals.detect.text = EmbedCaptions(*detector, plan.subgoals, config.policy.goal_dim, ResolvedVlmDir(config));
  goals.infer = {config.rewards, config.plan_order};
  goals.env_reward_share = config.env_reward_share;
  // The goal: the normalised mean of the sub-goal embeddings (distinct per plan; the word-level
  // VLM tokenizer knows caption words only, so the instruction itself cannot be embedded).
  RunGoal goal;
  goal.task = task;
  goal.store_task = config.task;
  goal.embedding.assign(config.policy.goal_dim, 0.f);
  for (const auto& row : goals.detect.text) {
    for (size_t i = 0; i < row.size(); ++i) goal.embedding[i] += row[i];
  }
  double norm = 0;
  for (float v : goal.embedding) norm += v * v;
  for (float& v : goal.embedding) v = static_cast<float>(v / std::sqrt(norm));
  goals.goals.push_back(std::move(goal));
  RunDirectory run_dir(dir, kTaskRun);
  if (run_id.empty()) run_id = run_dir.NewRunId();
  std::unique_ptr<CollectInferRun> run(new CollectInferRun());
  run->loop_ = std::make_unique<RoundLoop>(std::move(config), std::move(goals), std::move(detector), std::move(run_dir),
                                           std::move(run_id), std::move(factory), read_only);
  return run;
}

std::unique_ptr<CollectInferRun> CollectInferRun::Create(const AgentConfig& config, const std::string& dir,
                                                         CollectorFactory factory) {
  const RunDirectory run_dir(dir, kTaskRun);
  run_dir.CheckNew();
  const std::string run_id = run_dir.NewRunId();
  auto run = Build(config, dir, run_id, std::move(factory), false);  // plans, loads the VLM: fails before anything is written
  run_dir.Create();
  run_dir.WriteJson(run_file::kConfig, AgentConfigToJson(run->config()));
  run_dir.WriteJson(run_file::kPlan, nlohmann::json{{"task", config.task},
                                                    {"planner", config.planner.backend},
                                                    {"subgoals", CaptionTexts(run->subgoals().captions)}});
  run_dir.StartMetrics(MetricsCsvHeader());
  run_dir.WriteText(run_file::kRunId, run_id + "\n");
  return run;
}

std::unique_ptr<CollectInferRun> CollectInferRun::Resume(const std::string& dir, int64_t max_env_steps,
                                                         CollectorFactory factory) {
  const RunDirectory run_dir(dir, kTaskRun);
  run_dir.CheckExisting();
  AgentConfig config = AgentConfigFromJson(run_dir.ReadJson(run_file::kConfig), run_dir.path(run_file::kConfig));
  if (max_env_steps > 0) config.max_env_steps = max_env_steps;
  std::string run_id = run_dir.ReadRunId();
  const bool had_id = !run_id.empty();
  if (!had_id) run_id = run_dir.NewRunId();
  auto run = Build(config, dir, run_id, std::move(factory), false);
  if (!had_id) run_dir.WriteText(run_file::kRunId, run_id + "\n");  // a run from before run ids
  run->loop_->Restore();
  return run;
}

std::unique_ptr<CollectInferRun> CollectInferRun::Open(const std::string& given, int horizon) {
  const std::string dir = given.empty() ? AssetPath(kShippedStackPolicy) : given;
  const RunDirectory run_dir(dir, kTaskRun);
  run_dir.CheckExisting();
  AgentConfig config = AgentConfigFromJson(run_dir.ReadJson(run_file::kConfig), run_dir.path(run_file::kConfig));
  if (horizon > 0) config.env.horizon = horizon;
  auto run = Build(config, dir, run_dir.ReadRunId(), nullptr, true);
  run->loop_->Restore();
  if (run->history().empty()) throw Error(dir + " has no checkpoint yet: nothing to inspect");
  return run;
}

RoundMetrics CollectInferRun::Step() { return loop_->Step(); }
bool CollectInferRun::Finished() const { return loop_->Finished(); }
std::vector<Episode> CollectInferRun::Rollouts(const policy::ActConfig& act, uint64_t stream_seed, int episodes) {
  return loop_->Rollouts(0, act, stream_seed, episodes);
}
std::unique_ptr<policy::PolicyActor> CollectInferRun::Snapshot() const { return loop_->Snapshot(); }
const std::vector<float>& CollectInferRun::goal() const { return loop_->goals().goals.at(0).embedding; }
policy::ActionGrid CollectInferRun::grid() const { return loop_->grid(); }
const std::vector<RoundMetrics>& CollectInferRun::history() const { return loop_->history(); }
const std::map<std::string, int64_t>& CollectInferRun::rewards_per_subgoal() const { return loop_->rewards_per_subgoal(); }
const SubgoalSet& CollectInferRun::subgoals() const { return loop_->goals().detect; }
const AgentConfig& CollectInferRun::config() const { return loop_->config(); }
const std::string& CollectInferRun::dir() const { return loop_->dir().dir(); }
double CollectInferRun::session_seconds() const { return loop_->session_seconds(); }
const ExtractionStats& CollectInferRun::extraction() const { return loop_->extraction(); }

}  // namespace lcagent::agent

#include "skills/scheduler.h"

#include <filesystem>
#include <random>
#include <sstream>

#include <nlohmann/json.hpp>
#include <torch/torch.h>

#include "agent/round_loop.h"
#include "agent/round_metrics.h"
#include "agent/subgoal_rewards.h"
#include "core/assets.h"
#include "core/error.h"
#include "core/files.h"
#include "core/rng.h"
#include "core/run_directory.h"
#include "env/annotator.h"
#include "env/renderer.h"
#include "io/sha256.h"
#include "policy/bc_trainer.h"
#include "policy/policy_actor.h"
#include "skills/skill_run.h"
#include "vlm/detector.h"
#include "vlm/shipped_vlms.h"

namespace lcagent::skills {

using namespace lcagent::agent;  // the layer below: configs, episodes, collectors, rewards
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

// The env never ends an episode on its own horizon: the scheduler's budget does.
constexpr int kUnboundedHorizon = 1000000;

bool IsFailure(ScheduleEvent e) {
  return e == ScheduleEvent::kFalsePositive || e == ScheduleEvent::kSkillLimit || e == ScheduleEvent::kVlmMissed ||
         e == ScheduleEvent::kKnockedOver;
}

}  // namespace

int SkillLibrary::IndexOf(const Caption& c) const {
  for (size_t i = 0; i < skills.size(); ++i) {
    if (skills[i] == c) return static_cast<int>(i);
  }
  return -1;
}

SkillLibrary LoadSkillLibrary(const std::string& given, const std::string& vlm_dir) {
  const std::string dir = given.empty() ? AssetPath(kShippedSkills) : given;
  const RunDirectory root(dir, SkillsDirectoryKind());
  root.CheckExisting({run_file::kConfig, run_file::kSkills});
  SkillLibrary lib;
  lib.dir = dir;
  lib.config = SkillsConfigFromJson(root.ReadJson(run_file::kConfig), root.path(run_file::kConfig));
  lib.skills = ParseSkillList(lib.config.skills);
  const json info = root.ReadJson(run_file::kSkills);
  const fs::path policy_path = root.path(run_file::kPolicy);
  if (!fs::exists(policy_path)) {
    throw Error(dir + " has no policy.safetensors yet: its first round has not finished (lcagent train-skills "
                "--resume " + dir + ")");
  }
  policy::PolicyNet net{nullptr};
  try {
    net = policy::LoadPolicy(policy_path.string());
  } catch (const Error& e) {
    throw Error("cannot load the skills' policy " + policy_path.string() + ": " + e.what() +
                " (the file is damaged; resume the training to write it again)");
  }
  const policy::PolicyConfig& trained = lib.config.agent.policy;
  const policy::PolicyConfig& loaded = net->config;
  if (loaded.grid != trained.grid || loaded.goal_dim != trained.goal_dim || loaded.head != trained.head) {
    throw Error(policy_path.string() + " is a policy with a " + std::to_string(loaded.grid) + "x" +
                std::to_string(loaded.grid) + " grid, " + std::to_string(loaded.goal_dim) + "-d goals and the " +
                loaded.head + " head, but " + dir + "/config.json says " + std::to_string(trained.grid) + "x" +
                std::to_string(trained.grid) + ", " + std::to_string(trained.goal_dim) + "-d, " + trained.head +
                ": the policy belongs to another skills directory");
  }
  lib.policy = std::make_shared<const policy::PolicyActor>(net);
  lib.vlm_dir = vlm_dir.empty() ? ResolvedVlmDir(lib.config.agent) : vlm::ResolveVlmDir(vlm_dir);
  lib.vlm_sha256 = Sha256File((fs::path(lib.vlm_dir) / "model.safetensors").string());
  const std::string trained_sha = info.value("vlm_sha256", "");
  if (!trained_sha.empty() && trained_sha != lib.vlm_sha256) {
    throw Error("the skills in " + dir + " were trained with the VLM " + info.value("vlm_dir", "?") + " (SHA-256 " +
                trained_sha.substr(0, 12) + "...), but " + lib.vlm_dir + " holds other weights (" +
                lib.vlm_sha256.substr(0, 12) + "...): their goals are that VLM's embeddings; pass --vlm with the "
                "skills' VLM or train the skills again with this one");
  }
  lib.detector = std::make_shared<const vlm::Detector>(vlm::Detector::Load(lib.vlm_dir));
  lib.text = EmbedCaptions(*lib.detector, lib.skills, loaded.goal_dim, lib.vlm_dir);
  lib.goals = SkillGoals(*lib.detector, lib.skills);
  // The policy's round: the last complete row of metrics.csv, read by its header (a row cut short
  // by a training still running ends the reading).
  agent::MetricsColumns columns;
  for (const Caption& c : lib.skills) columns.goal_slugs.push_back(SkillSlug(c));
  const std::string metrics = root.path(run_file::kMetrics);
  std::stringstream lines(ReadTextFile(metrics));
  std::string header;
  std::getline(lines, header);
  for (std::string line; std::getline(lines, line);) {
    if (line.empty()) continue;
    try {
      lib.round = agent::ParseMetricsRow(header, line, columns, metrics).round;
    } catch (const Error&) {
      break;
    }
  }
  return lib;
}

std::vector<Caption> MissingSkills(const SkillLibrary& library, const std::vector<Caption>& plan) {
  std::vector<Caption> missing;
  for (const Caption& c : plan) {
    bool listed = false;
    for (const Caption& m : missing) listed = listed || m == c;
    if (library.IndexOf(c) < 0 && !listed) missing.push_back(c);
  }
  return missing;
}

int ResumePoint(const std::vector<Caption>& plan, const std::vector<bool>& holds) {
  if (holds.size() != plan.size()) throw Error("ResumePoint: one truth per plan caption expected");
  const int n = static_cast<int>(plan.size());
  for (int i = 0; i < n; ++i) {
    if (holds[i]) continue;
    if (plan[i].kind == CaptionKind::kGrasping && i + 1 < n && holds[i + 1]) continue;
    return i;
  }
  return n;
}

std::string ScheduleEndName(ScheduleEnd end) {
  switch (end) {
    case ScheduleEnd::kSolved: return "solved";
    case ScheduleEnd::kPlanSpent: return "plan_spent";
    case ScheduleEnd::kStepBudget: return "step_budget";
    case ScheduleEnd::kRetriesSpent: return "retries_spent";
  }
  return "?";
}

std::string ScheduleEventName(ScheduleEvent e) {
  switch (e) {
    case ScheduleEvent::kNone: return "none";
    case ScheduleEvent::kReached: return "reached";
    case ScheduleEvent::kFalsePositive: return "vlm_false_positive";
    case ScheduleEvent::kSkillLimit: return "skill_limit";
    case ScheduleEvent::kVlmMissed: return "vlm_missed";
    case ScheduleEvent::kKnockedOver: return "knocked_over";
    case ScheduleEvent::kUndone: return "re_entered";
  }
  return "?";
}

std::string ScheduledEpisode::FailureKind() const {
  if (solved) return "";
  return failure != ScheduleEvent::kNone ? ScheduleEventName(failure) : ScheduleEndName(end);
}

json ScheduledEpisode::ToJson(const std::vector<Caption>& plan) const {
  json steps_j = json::array();
  for (size_t t = 0; t < steps.size(); ++t) {
    const ScheduledStep& s = steps[t];
    json events = json::array();
    for (ScheduleEvent e : s.events) events.push_back(ScheduleEventName(e));
    json scores = json::object(), truth = json::object();
    for (size_t i = 0; i < plan.size(); ++i) {
      scores[std::to_string(i)] = s.scores[i];
      truth[std::to_string(i)] = static_cast<bool>(s.truth[i]);
    }
    steps_j.push_back({{"step", t + 1}, {"subgoal", s.subgoal},
                       {"skill", s.subgoal < static_cast<int>(plan.size()) ? CaptionText(plan[s.subgoal]) : ""},
                       {"cell", s.cell}, {"vlm_scores", scores}, {"annotator", truth}, {"events", events}});
  }
  return {{"reset_seed", reset_seed}, {"solved", solved}, {"end", ScheduleEndName(end)},
          {"failure", solved ? json(nullptr) : json(FailureKind())}, {"retries", retries},
          {"final_captions", CaptionTexts(final_captions)}, {"steps", steps_j}};
}

Scheduler::Scheduler(const SkillLibrary& library, SchedulerConfig config)
    : library_(library), config_(config), grid_{library.policy->config().grid, library.config.agent.env.workspace_half} {
  if (config_.skill_step_limit < 1) throw Error("the skill step limit must be at least 1");
  if (config_.max_retries < 0) throw Error("the number of retries must not be negative");
  StackEnvConfig env = library.config.agent.env;
  env.horizon = kUnboundedHorizon;
  env_ = std::make_unique<StackEnv>(env, TripleStackTask());
  renderer_ = std::make_unique<Renderer>(env_->model());
}

Scheduler::~Scheduler() = default;

double Scheduler::gamma() const { return library_.detector->gamma(); }

void CheckPlanSkills(const SkillLibrary& library, const std::vector<Caption>& plan) {
  if (plan.empty()) throw Error("the plan has no sub-goals");
  const std::vector<Caption> missing = MissingSkills(library, plan);
  if (missing.empty()) return;
  std::string names;
  for (const Caption& c : missing) names += (names.empty() ? "'" : ", '") + CaptionText(c) + "'";
  throw Error("the plan needs skills that " + library.dir + " never learned: " + names +
              " (train them: lcagent train-skills --skills all)");
}

void Scheduler::CheckPlan(const std::vector<Caption>& plan) const { CheckPlanSkills(library_, plan); }

std::vector<float> Scheduler::Scores(const std::vector<Caption>& plan) {
  const std::vector<RgbImage> views = renderer_->Render(env_->model(), env_->data());
  const RenderConfig& rc = renderer_->config();
  std::vector<uint8_t> pixels;
  for (const RgbImage& im : views) pixels.insert(pixels.end(), im.pixels.begin(), im.pixels.end());
  const torch::Tensor batch = torch::from_blob(pixels.data(), {1, static_cast<int64_t>(views.size()), rc.height, rc.width, 3},
                                               torch::kUInt8);
  const torch::Tensor emb = library_.detector->Embed(batch).contiguous();
  const int d = static_cast<int>(emb.size(1));
  std::vector<float> scores;
  for (const Caption& c : plan) {
    scores.push_back(Cosine(emb.data_ptr<float>(), library_.text[library_.IndexOf(c)].data(), d));
  }
  return scores;
}

ScheduledEpisode Scheduler::Run(const Task& task, const std::vector<Caption>& plan, uint64_t reset_seed,
                                const ScheduleObserver& observer) {
  CheckPlan(plan);
  const int n = static_cast<int>(plan.size());
  const int budget = config_.skill_step_limit * (n + (config_.recover ? config_.max_retries : 0));
  const double gamma = library_.detector->gamma();
  const OnTopRule& rule = library_.config.agent.env.on_top;
  ScheduledEpisode ep;
  ep.reset_seed = reset_seed;
  env_->set_physics_observer(nullptr);
  env_->set_task(task);
  env_->Reset(reset_seed);
  ScheduleStatus status;
  auto truth_of = [&] {
    std::vector<bool> t;
    for (const Caption& c : plan) t.push_back(CaptionHolds(env_->state(), c, rule));
    return t;
  };
  std::vector<float> scores = Scores(plan);
  ep.initial_scores = scores;
  std::vector<bool> ever_true = truth_of();
  auto holds = [&] {
    std::vector<bool> h;
    for (float s : scores) h.push_back(s > gamma);
    return h;
  };
  int current = config_.recover ? ResumePoint(plan, holds()) : 0;
  if (!config_.recover) {
    while (current < n && scores[current] > gamma) ++current;  // already true: nothing to do
  }
  status.subgoal = current;
  status.score = current < n ? scores[current] : 0.f;
  if (observer) {
    observer(env_->model(), env_->data(), status);
    env_->set_physics_observer([&](const mjModel* m, const mjData* d) { observer(m, d, status); }, 16);
  }
  int in_skill = 0;
  // Greedy acting; after a closed-loop re-entry or retry the policy samples (the training's
  // exploration, without uniform actions) until the next sub-goal is reached, since a greedy policy
  // in the state it failed from repeats the failure (measured: README).
  std::mt19937_64 rng(DeriveSeed(reset_seed, 17));
  policy::ActConfig greedy;
  greedy.greedy = true;
  policy::ActConfig retry = library_.config.agent.act;
  retry.epsilon = 0;
  bool retrying = false;
  ep.end = ScheduleEnd::kPlanSpent;
  while (true) {
    if (current >= n) {
      ep.end = ScheduleEnd::kPlanSpent;
      break;
    }
    if (static_cast<int>(ep.steps.size()) >= budget) {
      ep.end = ScheduleEnd::kStepBudget;
      break;
    }
    ScheduledStep step;
    step.subgoal = current;
    const std::vector<float>& goal = library_.goals[library_.IndexOf(plan[current])];
    const torch::Tensor g = torch::from_blob(const_cast<float*>(goal.data()), {static_cast<int64_t>(goal.size())},
                                             torch::kFloat32);
    step.cell = library_.policy->Act(g, StateVector(env_->state()), retrying ? retry : greedy, rng);
    const auto xy = grid_.CenterOf(step.cell);
    const StepResult r = env_->Step(Action{xy[0], xy[1]});
    ++in_skill;
    scores = Scores(plan);
    step.scores = scores;
    step.truth = truth_of();
    for (int i = 0; i < n; ++i) {
      if (plan[i].kind == CaptionKind::kOnTop && ever_true[i] && !step.truth[i]) {
        step.events.push_back(ScheduleEvent::kKnockedOver);
        ever_true[i] = false;  // counted once per fall
      }
      if (step.truth[i]) ever_true[i] = true;
    }
    if (r.solved) {
      ep.solved = true;
      ep.end = ScheduleEnd::kSolved;
      ep.steps.push_back(step);
      break;
    }
    int next = current;
    bool moved_back = false;
    if (config_.recover) {
      next = ResumePoint(plan, holds());
      moved_back = next < current;
    } else if (scores[current] > gamma) {
      next = current + 1;
    }
    if (next > current) {
      // Moved on: each passed sub-goal the annotator does not confirm was a false positive.
      bool all_true = true;
      for (int i = current; i < next; ++i) all_true = all_true && (step.truth[i] || (i + 1 < n && step.truth[i + 1]));
      step.events.push_back(all_true ? ScheduleEvent::kReached : ScheduleEvent::kFalsePositive);
      in_skill = 0;
      retrying = false;
    } else if (moved_back) {
      step.events.push_back(ScheduleEvent::kUndone);
      ++ep.retries;
      in_skill = 0;
      retrying = true;
    } else if (in_skill >= config_.skill_step_limit) {
      step.events.push_back(step.truth[current] ? ScheduleEvent::kVlmMissed : ScheduleEvent::kSkillLimit);
      in_skill = 0;
      if (config_.recover) {
        ++ep.retries;  // the same sub-goal again
        retrying = true;
      } else {
        next = current + 1;  // open-loop: the plan goes on
      }
    }
    current = next;
    status.step = static_cast<int>(ep.steps.size()) + 1;
    status.subgoal = current;
    status.score = current < n ? scores[current] : 0.f;
    ep.steps.push_back(step);
    if (observer) {
      status.step_end = true;
      observer(env_->model(), env_->data(), status);
      status.step_end = false;
    }
    if (config_.recover && ep.retries > config_.max_retries) {
      ep.end = ScheduleEnd::kRetriesSpent;
      break;
    }
  }
  for (const ScheduledStep& s : ep.steps) {
    for (ScheduleEvent e : s.events) {
      if (ep.failure == ScheduleEvent::kNone && IsFailure(e)) ep.failure = e;
    }
  }
  if (ep.solved) ep.failure = ScheduleEvent::kNone;
  ep.final_captions = TrueCaptions(env_->state(), library_.config.agent.env.on_top);
  status.done = true;
  status.outcome = ep.solved ? "solved" : "failed: " + ep.FailureKind();
  status.step = static_cast<int>(ep.steps.size());
  if (observer) {
    env_->set_physics_observer(nullptr);
    observer(env_->model(), env_->data(), status);
  }
  return ep;
}

}  // namespace lcagent::skills

namespace lcagent::skills {

double CommandRun::success() const {
  if (episodes.empty()) return 0;
  int solved = 0;
  for (const ScheduledEpisode& e : episodes) solved += e.solved;
  return static_cast<double>(solved) / episodes.size();
}

std::map<std::string, int> CommandRun::failures() const {
  std::map<std::string, int> out;
  for (const ScheduledEpisode& e : episodes) {
    if (!e.solved) ++out[e.FailureKind()];
  }
  return out;
}

nlohmann::json CommandRun::ToJson(bool with_episodes) const {
  const nlohmann::json plan_j = CaptionTexts(plan);
  int64_t steps = 0, retries = 0;
  for (const ScheduledEpisode& e : episodes) {
    steps += static_cast<int64_t>(e.steps.size());
    retries += e.retries;
  }
  nlohmann::json j = {{"command", command}, {"task", TaskText(task)}, {"plan", plan_j},
                      {"episodes", episodes.size()}, {"success", success()}, {"failures", failures()},
                      {"mean_steps", episodes.empty() ? 0.0 : double(steps) / episodes.size()},
                      {"retries", retries}};
  if (with_episodes) {
    nlohmann::json list = nlohmann::json::array();
    for (const ScheduledEpisode& e : episodes) list.push_back(e.ToJson(plan));
    j["episode_log"] = list;
  }
  return j;
}

CommandRun ScheduleCommand(Scheduler& scheduler, const std::string& command, const Task& task,
                           const std::vector<Caption>& plan, uint64_t seed, int first_episode, int episodes,
                           const std::function<ScheduleObserver(int k)>& observer,
                           const std::function<void(int done)>& progress) {
  scheduler.CheckPlan(plan);
  CommandRun run;
  run.command = command;
  run.task = task;
  run.plan = plan;
  for (int i = 0; i < episodes; ++i) {
    const int k = first_episode + i;
    run.episodes.push_back(scheduler.Run(task, plan, DeriveSeed(seed, static_cast<uint64_t>(k)),
                                         observer ? observer(k) : ScheduleObserver()));
    if (progress) progress(i + 1);
  }
  return run;
}

}  // namespace lcagent::skills

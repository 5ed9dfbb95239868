// The scheduler (paper, section 5.3 and Algorithm 1 at test time): a command's plan executed as a
// sequence of learned skills, each acting until the VLM says its caption holds.
//
// Open-loop (the paper's): sub-goal i's skill acts until the VLM's cosine of the current view with
// caption i exceeds gamma, or until skill_step_limit steps have passed; then sub-goal i + 1. The
// episode ends when the command's task is solved (the env predicate), the plan is spent, or the
// step budget (plan length x skill_step_limit) is.
// Closed-loop (`recover`): after every step the VLM's view of every plan caption gives the resume
// point (ResumePoint: the first sub-goal whose effect is missing); the scheduler goes there, forward
// when the active one was reached, back when an achieved one was undone (a tower fell), and retries
// a skill that ran past its limit; each backward move or retry spends one of max_retries, and the
// budget grows by max_retries x skill_step_limit steps. After a re-entry or retry the skill samples
// its actions (the training temperature) instead of acting greedily, until a sub-goal is reached.
// Every step records which skill acted, what the VLM said of each plan caption, what the annotator
// knows, and the events; a failed episode is classified by its first failure event.
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "skills/skills.h"
#include "core/caption.h"
#include "core/image.h"
#include "core/task.h"
#include "env/stack_env.h"
#include "policy/action_grid.h"

namespace lcagent::vlm {
class Detector;
}
namespace lcagent::policy {
class PolicyActor;
}
namespace lcagent {
class Renderer;
}

namespace lcagent::skills {

// A trained SKILLS/ directory, loaded and checked.
struct SkillLibrary {
  std::string dir;
  SkillsConfig config;
  std::vector<Caption> skills;             // in goal order
  std::vector<std::vector<float>> text;    // the VLM's text embedding of each skill's caption (detection)
  std::vector<std::vector<float>> goals;   // the policy's goal of each skill (SkillGoals)
  std::shared_ptr<const vlm::Detector> detector;
  std::string vlm_dir, vlm_sha256;
  // The trained policy as a frozen snapshot (Act is const and thread-safe: schedulers share it).
  std::shared_ptr<const policy::PolicyActor> policy;
  int round = 0;                           // the training round of the policy (metrics.csv)
  // The skill of a caption, or -1 when it was never learned.
  int IndexOf(const Caption& c) const;
};

// Loads SKILLS/ (config.json, skills.json, policy.safetensors; "" the shipped skills,
// assets/models/skills) with the VLM it was trained with, or `vlm_dir` when given, which must be
// the same weights. Throws lcagent::Error naming the problem and
// the fix: not a skills directory, a missing or truncated policy, a policy of another grid or goal
// size than the config, another VLM's weights.
SkillLibrary LoadSkillLibrary(const std::string& dir, const std::string& vlm_dir = "");

// The skills a plan needs that the library lacks (empty: it can run).
std::vector<Caption> MissingSkills(const SkillLibrary& library, const std::vector<Caption>& plan);

// Throws lcagent::Error when the plan is empty or needs skills the library lacks, naming them and
// the fix (what Scheduler::CheckPlan and imitation's reading both check).
void CheckPlanSkills(const SkillLibrary& library, const std::vector<Caption>& plan);

// The first plan index whose effect is missing, given which plan captions hold now (holds[i] for
// plan[i]): a caption that holds is done, and so is a grasping caption whose next sub-goal holds
// (the object was grasped and then placed). plan.size() when every effect holds.
int ResumePoint(const std::vector<Caption>& plan, const std::vector<bool>& holds);

struct SchedulerConfig {
  bool recover = false;       // closed-loop (see the file comment)
  int skill_step_limit = 5;   // steps a skill may act per attempt
  int max_retries = 3;        // closed-loop: backward moves and retries allowed
};

// Why a scheduled episode ended, and what went wrong first.
enum class ScheduleEnd { kSolved, kPlanSpent, kStepBudget, kRetriesSpent };
std::string ScheduleEndName(ScheduleEnd end);

// Failure events (the first one in a failed episode is its failure kind).
enum class ScheduleEvent {
  kNone,
  kReached,          // the VLM said the active caption holds (annotator agrees)
  kFalsePositive,    // the VLM said it holds, the annotator says not: moved on too early
  kSkillLimit,       // the skill ran to its step limit and its caption never held (annotator)
  kVlmMissed,        // the skill ran to its step limit while its caption held (annotator), unseen by the VLM
  kKnockedOver,      // an "on top" sub-goal that held (annotator) stopped holding
  kUndone,           // closed-loop: the VLM's resume point moved back (re-entry)
};
std::string ScheduleEventName(ScheduleEvent e);

// One env step of a scheduled episode.
struct ScheduledStep {
  int subgoal = 0;                 // the plan index whose skill acted
  int cell = 0;                    // the action cell
  std::vector<float> scores;       // VLM cosine of the new view with each plan caption
  std::vector<bool> truth;         // annotator truth of each plan caption in the new state
  std::vector<ScheduleEvent> events;
};

struct ScheduledEpisode {
  uint64_t reset_seed = 0;
  bool solved = false;
  ScheduleEnd end = ScheduleEnd::kPlanSpent;
  ScheduleEvent failure = ScheduleEvent::kNone;  // first failure event of a failed episode (kNone: none)
  int retries = 0;
  std::vector<float> initial_scores;
  std::vector<ScheduledStep> steps;
  std::vector<Caption> final_captions;           // the annotator's true captions at the end
  // "skill_limit", "plan_spent" ...: the failure event's name, else the end's (failed episodes only).
  std::string FailureKind() const;
  nlohmann::json ToJson(const std::vector<Caption>& plan) const;
};

// What a video frame shows besides the scene.
struct ScheduleStatus {
  int step = 0;             // env steps so far
  int subgoal = 0;          // active plan index (plan.size() when spent)
  float score = 0;          // the VLM's last cosine with the active caption
  bool step_end = false;    // the call right after env step `step`
  bool done = false;
  std::string outcome;      // with done: "solved", or "failed: <failure kind>"
};
// Called with the scene at reset, every few physics steps inside each env step, after each env step
// (status.step_end) and once more at the end (status.done).
using ScheduleObserver = std::function<void(const mjModel*, const mjData*, const ScheduleStatus&)>;

// Runs scheduled episodes in one env (one thread).
class Scheduler {
 public:
  Scheduler(const SkillLibrary& library, SchedulerConfig config);
  ~Scheduler();
  // Throws lcagent::Error naming the missing skills (before anything acts).
  void CheckPlan(const std::vector<Caption>& plan) const;
  // One episode of `task` from StackEnv::Reset(reset_seed).
  ScheduledEpisode Run(const Task& task, const std::vector<Caption>& plan, uint64_t reset_seed,
                       const ScheduleObserver& observer = nullptr);
  double gamma() const;
  const SchedulerConfig& config() const { return config_; }
  // The scene the episodes run in (for a video renderer of the caller's).
  const mjModel* model() const { return env_->model(); }

 private:
  std::vector<float> Scores(const std::vector<Caption>& plan);  // of the env's current view

  const SkillLibrary& library_;
  SchedulerConfig config_;
  std::unique_ptr<StackEnv> env_;
  std::unique_ptr<Renderer> renderer_;
  policy::ActionGrid grid_;
};

}  // namespace lcagent::skills

namespace lcagent::skills {

// A command run by the scheduler over seeded starts: episode k resets with DeriveSeed(seed, k).
struct CommandRun {
  std::string command;
  Task task;                       // the command as the env's predicate reads it
  std::vector<Caption> plan;       // the planner's sub-goals
  std::vector<ScheduledEpisode> episodes;
  double success() const;
  // Failed episodes per failure kind (ScheduledEpisode::FailureKind).
  std::map<std::string, int> failures() const;
  // Summary (and every episode with `with_episodes`).
  nlohmann::json ToJson(bool with_episodes) const;
};

// Runs episodes first_episode .. first_episode + episodes - 1 of `command`; `observer(k)` gives the
// observer for episode k (may return an empty one); `progress(done)` after each episode.
CommandRun ScheduleCommand(Scheduler& scheduler, const std::string& command, const Task& task,
                           const std::vector<Caption>& plan, uint64_t seed, int first_episode, int episodes,
                           const std::function<ScheduleObserver(int k)>& observer = nullptr,
                           const std::function<void(int done)>& progress = nullptr);

}  // namespace lcagent::skills

#include "reproduce/stages.h"

#include <algorithm>

#include <fmt/format.h>

#include "core/error.h"
#include "core/rng.h"
#include "core/text.h"

namespace lcagent::reproduce {

namespace {

// The three tasks of the exploration study, with the budgets and targets of the paper's figure
// for each head (the pointer head reaches them in minutes; the grid and mixture heads are the
// paper's regime, measured to 10^5-3x10^5 env steps). The grid head, which reaches no target in
// its budget, is evaluated after every K-th round only: evaluation is a third of its round, and
// leaves the learning itself as it is (docs/performance.md: every other metrics.csv column the
// same for K=1 and K=10); "steps to a level" then has the resolution of K rounds. The costs are
// the mean seconds of a run of each head in the full reproduction (2 cores, two runs at a time).
struct ExploreTask {
  const char* slug;
  const char* text;
  double target;
  int64_t pointer_steps;
  int64_t regime_steps;
  int grid_eval_every;
  double pointer_cost_s, grid_cost_s, mixture_cost_s;
};
const std::vector<ExploreTask>& ExploreTasks() {
  static const std::vector<ExploreTask> tasks = {
      {"grasp_red", "Grasp the red object", 0.9, 5000, 20000, 2, 35, 80, 11},
      {"stack_red_on_blue", "Stack the red object on the blue object", 0.9, 20000, 100000, 5, 40, 330, 24},
      {"triple_stack", "Stack all three objects", 0.5, 60000, 300000, 5, 35, 1030, 330},
  };
  return tasks;
}

const char kCurriculum[] =
    "Stack the red object on the blue object;Stack the blue object on the green object;"
    "Stack the green object on the red object";

Job NewJob(std::string id, std::string stage) {
  Job j;
  j.id = std::move(id);
  j.stage = std::move(stage);
  return j;
}

std::vector<int> Seeds(const PlanOptions& o) {
  std::vector<int> seeds;
  for (int s = 0; s < SeedCount(o); ++s) seeds.push_back(s);
  return seeds;
}

std::vector<std::string> Concat(std::vector<std::string> a, const std::vector<std::string>& b) {
  a.insert(a.end(), b.begin(), b.end());
  return a;
}
const std::vector<std::string> kQuiet = {"--quiet", "--json"};

// One `lcagent train` run, resumed from its checkpoint after an interruption.
Job TrainJob(const std::string& stage, const std::string& id, const ExploreTask& t, const std::string& head,
             const std::string& rewards, int seed, int64_t steps, double cost_s,
             const std::vector<std::string>& flags = {}) {
  Job j = NewJob(id, stage);
  j.args = Concat(Concat({"train", "--task", t.text, "--policy-head", head, "--rewards", rewards, "--seed",
                          std::to_string(seed), "--steps", std::to_string(steps), "--target-success",
                          fmt::format("{}", t.target), "--out", "{dir}"},
                         flags),
                  kQuiet);
  j.resume_args = Concat({"train", "--resume", "{dir}", "--steps", std::to_string(steps)}, kQuiet);
  j.resume_marker = "config.json";
  j.cost_s = cost_s;
  j.steps = steps;
  j.expect = {{"task", t.text}, {"policy.head", head}, {"rewards", rewards}, {"seed", seed},
              {"target_success", t.target}};
  for (size_t i = 0; i + 1 < flags.size(); i += 2) {
    if (flags[i] == "--bc-symmetry") j.expect["bc_symmetry"] = flags[i + 1] == "true";
    if (flags[i] == "--bc-shift") j.expect["bc_shift"] = std::stoi(flags[i + 1]);
  }
  return j;
}

// Ours (VLM sub-goal rewards), the baseline (env reward) and, for the first seed, the oracle
// (the annotator's true captions) on each task, with one policy head.
std::vector<Job> ExploreJobs(const PlanOptions& o, const std::string& head, bool with_grasp, bool oracle,
                             const std::vector<std::string>& flags) {
  const std::string stage = "explore-" + head;
  std::vector<Job> jobs;
  for (const ExploreTask& t : ExploreTasks()) {
    if (!with_grasp && std::string(t.slug) == "grasp_red") continue;
    const bool pointer = head == "pointer";
    const int64_t steps = pointer ? t.pointer_steps : t.regime_steps;
    const double cost = pointer ? t.pointer_cost_s : head == "grid" ? t.grid_cost_s : t.mixture_cost_s;
    std::vector<std::string> task_flags = flags;
    if (head == "grid") task_flags = Concat(task_flags, {"--eval-every", std::to_string(t.grid_eval_every)});
    for (int s : Seeds(o)) {
      std::vector<std::string> rewards = {"vlm", "env"};
      if (oracle && s == 0) rewards.push_back("oracle");
      for (const std::string& r : rewards) {
        jobs.push_back(TrainJob(stage, fmt::format("explore/{}/{}/{}_seed{}", head, t.slug, r, s), t, head, r, s,
                                steps, cost, task_flags));
      }
    }
  }
  return jobs;
}

std::vector<Job> SparsenessJobs(const PlanOptions& o) {
  const bool full = o.scale == Scale::kFull;
  struct Row {
    const char* slug;
    const char* task;
    std::vector<std::string> flags;
    double cost_s;
  };
  std::vector<Row> rows = {
      {"grasp_red", "Grasp the red object", {"--steps", "20000"}, 27},
      {"stack_red_on_blue", "Stack the red object on the blue object", {"--steps", "50000"}, 45},
  };
  // Too sparse to count directly: two-level splitting (src/env/sparseness.h), ~4.5 min.
  if (full)
    rows.push_back({"triple_stack", "Stack all three objects",
                    {"--method", "split", "--episodes", "15000", "--continuations", "30"}, 270});
  std::vector<Job> jobs;
  for (const Row& r : rows) {
    Job j = NewJob(std::string("sparseness/") + r.slug, "sparseness");
    j.args = Concat(Concat({"sparseness", "--task", r.task, "--seed", "0", "--threads", "2"}, r.flags), kQuiet);
    j.cost_s = r.cost_s;
    jobs.push_back(j);
  }
  return jobs;
}

std::vector<Job> VlmStudyJobs(const PlanOptions& o) {
  if (o.scale != Scale::kFull) return {};
  Job j = NewJob("vlm-study/study", "vlm-study");
  j.args = Concat({"vlm-study", "--out", "{dir}", "--sizes", "100,300,1000,3000,10000", "--heldout", "2000",
                   "--min-epochs", "40", "--min-samples", "40000", "--threads", "1"},
                  kQuiet);
  j.resume_args = Concat(j.args, {"--resume"});
  j.resume_marker = ".";
  j.cost_s = 3800;
  return {j};
}

std::vector<Job> ReuseJobs(const PlanOptions& o) {
  struct Head {
    const char* name;
    std::vector<std::string> flags;
    int64_t steps;
    double cost_s;
  };
  std::vector<Head> heads = {{"pointer", {}, 20000, 130}};
  if (o.scale == Scale::kFull)
    heads.push_back({"mixture", {"--policy-head", "mixture", "--bc-symmetry", "true", "--bc-shift", "4"}, 500000, 90});
  std::vector<Job> jobs;
  for (const Head& h : heads) {
    for (int s : Seeds(o)) {
      for (const char* reuse : {"on", "off"}) {
        const std::string name = std::string(reuse) == "on" ? "reuse" : "scratch";
        Job j = NewJob(fmt::format("reuse/{}/seed{}/{}", h.name, s, name), "reuse");
        j.args = Concat(Concat({"curriculum", "--tasks", kCurriculum, "--reuse", reuse, "--store", "{dir}_store",
                                "--out", "{dir}", "--seed", std::to_string(s), "--steps", std::to_string(h.steps),
                                "--target-success", "0.9"},
                               h.flags),
                        kQuiet);
        j.resume_args = j.args;  // the same command continues a curriculum
        j.resume_marker = ".";
        // With reuse, a task's round 0 first trains on what the store extracted (--reuse-bc-steps).
        j.cost_s = h.cost_s * (name == "reuse" ? 1.6 : 1.0);
        jobs.push_back(j);
      }
    }
  }
  return jobs;
}

// `lcagent train-skills` of the 9 skills for 20,000 env steps (`flags` first, e.g. --vlm), resumed
// from its checkpoint after an interruption.
Job TrainSkillsJob(const std::string& id, const std::string& stage, const std::vector<std::string>& flags, int seed,
                   double cost_s) {
  Job j = NewJob(id, stage);
  j.args = Concat(Concat(Concat({"train-skills"}, flags), {"--seed", std::to_string(seed), "--steps", "20000", "--out",
                                                          "{dir}"}),
                  kQuiet);
  j.resume_args = Concat({"train-skills", "--resume", "{dir}", "--steps", "20000"}, kQuiet);
  j.resume_marker = "config.json";
  j.steps = 20000;
  j.cost_s = cost_s;
  return j;
}

// `lcagent run` of one command, open- or closed-loop; the first also writes a few episodes as video.
Job ScheduleJob(const std::string& id, const std::string& skills, const std::string& command, bool closed,
                int episodes, bool video) {
  Job j = NewJob(id, "skills");
  j.args = {"run", command, "--episodes", std::to_string(episodes), "--seed", "7000001"};
  if (!skills.empty()) j.args.insert(j.args.end(), {"--skills", skills});
  if (closed) j.args.push_back("--recover");
  if (video) j.args.insert(j.args.end(), {"--video", "{dir}/episodes.mp4", "--video-episodes", "3"});
  j.args = Concat(j.args, kQuiet);
  j.cost_s = 1 + 0.025 * episodes;
  return j;
}

std::vector<Job> SkillsJobs(const PlanOptions& o) {
  if (o.scale == Scale::kQuick)  // the shipped skills (assets/models/skills) on a new command
    return {ScheduleJob("skills/shipped/stack_all_three_closed", "", "Stack all three objects", true, 20, true)};
  std::vector<Job> jobs;
  for (int s : Seeds(o)) {
    const Job t = TrainSkillsJob(fmt::format("skills/train/seed{}", s), "skills", {}, s, 330);
    jobs.push_back(t);
    int n = 0;
    for (const std::string& c : NewCommands()) {
      for (bool closed : {false, true}) {
        Job r = ScheduleJob(fmt::format("skills/run/seed{}/{:02d}_{}", s, n, closed ? "closed" : "open"),
                            "{report}/" + t.id, c, closed, 100, s == 0 && n == 6 && closed);
        r.after = {t.id};
        jobs.push_back(r);
      }
      ++n;
    }
  }
  return jobs;
}

std::vector<Job> ImitationJobs(const PlanOptions& o) {
  const bool full = o.scale == Scale::kFull;
  std::vector<Job> jobs;
  std::string skills;  // "": the shipped skills, trained with the shipped holders VLM
  if (full) {
    // The VLM that reads hands (procedural holders in half the varied renders) and the skills
    // trained with it, as assets/models/vlm_holders and assets/models/skills were made.
    Job data = NewJob("imitation/vlm/train_data", "imitation");
    data.args = Concat({"vlm-data", "--pairs", "9000", "--seed", "7", "--variety", "--holders", "0.5", "--out",
                        "{dir}/train.h5"},
                       kQuiet);
    data.cost_s = 55;
    Job held = NewJob("imitation/vlm/heldout_data", "imitation");
    held.args = Concat({"vlm-data", "--pairs", "2000", "--seed", "101", "--out", "{dir}/heldout.h5"}, kQuiet);
    held.cost_s = 16;
    Job vlm = NewJob("imitation/vlm/model", "imitation");
    vlm.args = Concat({"vlm-train", "--data", "{report}/" + data.id + "/train.h5", "--eval",
                       "{report}/" + held.id + "/heldout.h5", "--epochs", "20", "--eval-every", "5", "--seed", "0",
                       "--out", "{dir}"},
                      kQuiet);
    vlm.resume_args = Concat({"vlm-train", "--resume", "{dir}"}, kQuiet);
    vlm.resume_marker = "checkpoint";
    vlm.after = {data.id, held.id};
    vlm.cost_s = 620;
    Job sk = TrainSkillsJob("imitation/skills", "imitation", {"--vlm", "{report}/" + vlm.id}, 0, 190);
    sk.after = {vlm.id};
    skills = "{report}/" + sk.id;
    jobs.insert(jobs.end(), {data, held, vlm, sk});
  }
  const std::vector<std::string> embodiments =
      full ? std::vector<std::string>{"hand", "tool", "gripper"} : std::vector<std::string>{"hand"};
  const int demos = full ? 50 : 1;
  // Quick reads with the shipped skills and VLM, full with the ones it trained: other jobs.
  const std::string base = full ? "imitation" : "imitation/shipped";
  // The demonstrated commands: the six two-object stacks, Triple Stack and the two sequences.
  const std::vector<std::string> commands(NewCommands().begin(), NewCommands().begin() + 9);
  for (const std::string& e : embodiments) {
    for (int i = 0; i < demos; ++i) {
      const std::string& command = full ? commands[DeriveSeed(17, i) % commands.size()] : commands[6];
      Job demo = NewJob(fmt::format("{}/demos/{}/demo{:02d}", base, e, i), "imitation");
      demo.args = Concat({"demo-video", "--command", command, "--embodiment", e, "--seed",
                          std::to_string(6000000 + i), "--out", "{dir}/demo.mp4"},
                         kQuiet);
      demo.failure_is_result = true;  // the expert failed: the video is kept, not solved
      demo.cost_s = 1.7;
      Job read = NewJob(fmt::format("{}/read/{}/demo{:02d}", base, e, i), "imitation");
      read.args = {"imitate", "--video", "{report}/" + demo.id + "/demo.mp4", "--seed", std::to_string(9000000 + i)};
      if (!skills.empty()) read.args.insert(read.args.end(), {"--skills", skills});
      if (i == 0) read.args.insert(read.args.end(), {"--out-video", "{dir}/imitation.mp4", "--strip", "{dir}/strip.png"});
      read.args = Concat(Concat(read.args, {"--log-frames"}), kQuiet);
      read.failure_is_result = true;  // a refused reading is a measured failure
      read.after = {demo.id};
      if (!skills.empty()) read.after.push_back("imitation/skills");
      read.cost_s = 1.7;
      jobs.push_back(demo);
      jobs.push_back(read);
    }
  }
  return jobs;
}

}  // namespace

const char* ScaleName(Scale scale) { return scale == Scale::kQuick ? "quick" : "full"; }

int SeedCount(const PlanOptions& o) { return o.seeds > 0 ? o.seeds : o.scale == Scale::kQuick ? 1 : 3; }

const std::vector<std::string>& NewCommands() {
  static const std::vector<std::string> commands = {
      "Stack the red object on the green object",
      "Stack the red object on the blue object",
      "Stack the green object on the red object",
      "Stack the green object on the blue object",
      "Stack the blue object on the red object",
      "Stack the blue object on the green object",
      "Stack all three objects",
      "Stack the red object on the blue object and then the green object on the red object",
      "Stack the blue object on the green object and then the red object on the blue object",
      "Put the green block onto the blue block",
      "Build a tower of all three blocks",
  };
  return commands;
}

const std::vector<StageSpec>& AllStages() {
  static const std::vector<StageSpec> stages = {
      {"sparseness", "Task sparseness: random-policy env steps per success (5.1)", SparsenessJobs},
      {"vlm-study", "VLM precision and recall grow with data; ~10^3 pairs suffice (appendix)", VlmStudyJobs},
      {"explore-pointer", "Exploration: ours against the env-reward baseline, pointer head (5.1)",
       [](const PlanOptions& o) { return ExploreJobs(o, "pointer", o.scale == Scale::kFull, o.scale == Scale::kFull, {}); }},
      {"explore-grid", "Exploration in the paper's regime: the prior-free grid head (5.1)",
       [](const PlanOptions& o) {
         return o.scale == Scale::kFull ? ExploreJobs(o, "grid", true, true, {}) : std::vector<Job>{};
       }},
      {"explore-mixture", "Exploration with the mixture head and BC on the scene's symmetries (5.1)",
       [](const PlanOptions& o) {
         return o.scale == Scale::kFull ? ExploreJobs(o, "mixture", true, true, {"--bc-symmetry", "true", "--bc-shift", "4"})
                                        : std::vector<Job>{};
       }},
      {"reuse", "Reuse of the lifelong buffer: each new task learned faster from the store (5.2)", ReuseJobs},
      {"skills", "Scheduling learned skills for commands never trained as tasks (5.3)", SkillsJobs},
      {"imitation", "Imitation of a video demonstration by a hand the VLM never saw (5.4)", ImitationJobs},
  };
  return stages;
}

std::vector<std::string> ParseStageList(const std::string& csv) {
  std::vector<std::string> names, known;
  for (const StageSpec& s : AllStages()) known.emplace_back(s.name);
  size_t start = 0;
  while (start <= csv.size() && !csv.empty()) {
    const size_t comma = std::min(csv.find(',', start), csv.size());
    const std::string name = Trim(csv.substr(start, comma - start));
    start = comma + 1;
    if (name.empty()) continue;
    if (std::find(known.begin(), known.end(), name) == known.end()) {
      const std::string near = ClosestName(name, known);
      throw Error(fmt::format("--only: no stage '{}'{}; the stages are {}", name,
                              near.empty() ? "" : "; did you mean '" + near + "'?", Join(known, ", ")));
    }
    if (std::find(names.begin(), names.end(), name) == names.end()) names.push_back(name);
  }
  return names;
}

std::vector<Job> PlanJobs(const PlanOptions& options, const std::vector<std::string>& only) {
  std::vector<Job> jobs;
  for (const StageSpec& s : AllStages()) {
    if (!only.empty() && std::find(only.begin(), only.end(), s.name) == only.end()) continue;
    for (Job& j : s.jobs(options)) jobs.push_back(std::move(j));
  }
  return jobs;
}

}  // namespace lcagent::reproduce

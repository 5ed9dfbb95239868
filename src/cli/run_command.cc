// `lcagent run --skills SKILLS/ "<command>"`: the planner decomposes the command, the scheduler
// chains the learned skills (agent/scheduler.h), open-loop or closed-loop (--recover).
#include <filesystem>
#include <memory>
#include <optional>
#include <sstream>

#include <fmt/format.h>
#include <nlohmann/json.hpp>
#include <spdlog/spdlog.h>

#include "agent/scene_recorder.h"
#include "skills/command_plan.h"
#include "skills/scheduler.h"
#include "cli/agent_options.h"
#include "cli/commands.h"
#include "cli/config_file.h"
#include "core/error.h"
#include "core/progress.h"
#include "io/png.h"
#include "planner/planner_registry.h"
#include "vlm/shipped_vlms.h"

namespace lcagent::cli {
namespace {

// Writes the scheduled episodes' frames: both cameras (2x) over a band with the command, the
// active sub-goal and the VLM's score.
class ScheduleVideo {
 public:
  ScheduleVideo(const std::string& path, const mjModel* model, std::string command, std::vector<Caption> plan,
                double gamma, std::string mode, std::string frames_dir)
      : recorder_(model, Recording(path)), command_(std::move(command)), plan_(std::move(plan)), gamma_(gamma),
        mode_(std::move(mode)), frames_dir_(std::move(frames_dir)) {
    if (!frames_dir_.empty()) std::filesystem::create_directories(frames_dir_);
    const RgbImage probe = Frame(model, nullptr, {});  // the views and the band: the video's size
    recorder_.OpenVideo(probe.width, probe.height);
  }

  skills::ScheduleObserver For(int episode) {
    return [this, episode](const mjModel* m, const mjData* d, const skills::ScheduleStatus& s) {
      episode_ = episode;
      const RgbImage frame = Frame(m, d, s);
      if (!frames_dir_.empty() && (s.step_end || s.step == 0 || s.done) && !(s.step == 0 && started_)) {
        WritePng(fmt::format("{}/ep{:03d}_step{:02d}{}.png", frames_dir_, episode, s.step, s.done ? "_end" : ""), frame);
      }
      // Hold the first and last frames of an episode for a second, so they can be read.
      const int repeat = (s.done || (s.step == 0 && !started_)) ? 30 : 1;
      started_ = !s.done;
      recorder_.AddToVideo(frame, repeat);
    };
  }
  void Close() { recorder_.Close(); }
  const std::string& path() const { return recorder_.video()->path(); }

 private:
  RgbImage Frame(const mjModel* m, const mjData* d, const skills::ScheduleStatus& s) {
    const RgbImage scene = d ? recorder_.Frame(m, d) : recorder_.Blank();
    const int n = static_cast<int>(plan_.size());
    std::vector<std::string> lines;
    lines.push_back(fmt::format("{} | {} | episode {} | step {}", command_, mode_, episode_, s.step));
    if (s.subgoal < n) {
      lines.push_back(fmt::format("sub-goal {}/{}: {}", s.subgoal + 1, n, CaptionText(plan_[s.subgoal])));
      lines.push_back(fmt::format("VLM score {:.2f} {} gamma {:.2f}", s.score, s.score > gamma_ ? ">" : "<=", gamma_));
    } else {
      lines.push_back("plan spent");
      lines.push_back("");
    }
    if (s.done) lines.back() = s.outcome;
    return recorder_.WithBand(scene, lines);
  }
  static agent::SceneRecording Recording(const std::string& path) {
    agent::SceneRecording r;
    r.video = path;
    r.open_at_first_frame = true;  // the frame's size includes the text band
    return r;
  }

  agent::SceneRecorder recorder_;
  std::string command_;
  std::vector<Caption> plan_;
  double gamma_;
  std::string mode_, frames_dir_;
  int episode_ = 0;
  bool started_ = false;
};

}  // namespace

void AddRunCommand(CLI::App& app, const GlobalOptions& global) {
  struct Options {
    std::string skills, command, video, vlm, frames;
    uint64_t seed = 7000001;
    int episodes = 1, first_episode = 0;
    int video_episodes = 5;
    bool log_episodes = false;
    skills::SchedulerConfig scheduler;
    PlannerOptions planner;
  };
  auto opt = std::make_shared<Options>();
  CLI::App* sub = app.add_subcommand(
      "run", "Carry out a command with learned skills: the planner's sub-goals, each skill until the VLM sees its caption");
  sub->add_option("command", opt->command, "The command, e.g. \"Stack all three objects\"")->required();
  sub->add_option("--skills", opt->skills,
                  "Skills directory (lcagent train-skills --out; default: the shipped skills, assets/models/skills)");
  sub->add_option("--seed", opt->seed, "Episode k starts from reset seed DeriveSeed(seed, k) (as lcagent eval's)")
      ->capture_default_str();
  sub->add_option("--episodes", opt->episodes, "Episodes (seeded starts)")->capture_default_str()->check(CLI::PositiveNumber);
  sub->add_option("--first-episode", opt->first_episode, "Index k of the first episode (to look at one)")
      ->capture_default_str()->check(CLI::NonNegativeNumber);
  sub->add_flag("--recover", opt->scheduler.recover,
                "Closed-loop: after every step re-enter the plan at the first sub-goal whose effect the VLM misses");
  sub->add_option("--skill-steps", opt->scheduler.skill_step_limit, "Steps a skill may act per attempt")
      ->capture_default_str()->check(CLI::PositiveNumber);
  sub->add_option("--retries", opt->scheduler.max_retries, "Closed-loop: re-entries and retries allowed per episode")
      ->capture_default_str()->check(CLI::NonNegativeNumber);
  sub->add_option("--video", opt->video, "MP4 of the first --video-episodes episodes (both cameras, sub-goal, VLM score)");
  sub->add_option("--frames", opt->frames, "With --video: also a PNG of every step's last frame in this directory");
  sub->add_option("--video-episodes", opt->video_episodes, "Episodes written to the video")
      ->capture_default_str()->check(CLI::PositiveNumber);
  sub->add_option("--vlm", opt->vlm, "VLM directory or shipped name (" + vlm::ShippedVlmNames() + "; default: the one the skills were trained with; must be the same weights)");
  sub->add_option("--planner", opt->planner.backend, "Planner backend: template, t5, http")->capture_default_str();
  sub->add_option("--planner-model", opt->planner.model_dir, "t5: model directory");
  sub->add_flag("--log-episodes", opt->log_episodes, "With --json: every episode's steps (skill, VLM scores, annotator, events)");
  AddJsonFlag(*sub, global);
  AddConfigFileOptions(*sub);
  sub->callback([opt, &global] {
    const skills::SkillLibrary lib = skills::LoadSkillLibrary(opt->skills, opt->vlm);
    const skills::CommandPlan plan = skills::PlanCommand(opt->command, opt->planner);
    const Task& task = plan.task;
    skills::Scheduler scheduler(lib, opt->scheduler);
    scheduler.CheckPlan(plan.subgoals);  // names a skill never learned before anything acts
    std::string plan_text;
    for (const Caption& c : plan.subgoals) plan_text += "\n  - " + CaptionText(c);
    const std::string mode = opt->scheduler.recover ? "closed-loop" : "open-loop";
    spdlog::info("{} | {} | skills {} (round {}) | {} episodes from seed {}\nplan:{}", opt->command, mode, lib.dir,
                 lib.round, opt->episodes, opt->seed, plan_text);
    std::unique_ptr<ScheduleVideo> video;
    if (!opt->video.empty()) {
      video = std::make_unique<ScheduleVideo>(opt->video, scheduler.model(), opt->command, plan.subgoals,
                                              scheduler.gamma(), mode, opt->frames);
    }
    ProgressLine progress("run", !global.quiet);
    auto observer = [&](int k) -> skills::ScheduleObserver {
      if (!video || k >= opt->first_episode + opt->video_episodes) return nullptr;
      return video->For(k);
    };
    const skills::CommandRun result = skills::ScheduleCommand(
        scheduler, opt->command, task, plan.subgoals, opt->seed, opt->first_episode, opt->episodes, observer,
        [&](int done) { progress.Update(fmt::format("{}/{} episodes", done, opt->episodes)); });
    if (video) video->Close();
    progress.Finish(fmt::format("{} episodes, success {}", opt->episodes, Percent(result.success())));
    nlohmann::json j = result.ToJson(opt->log_episodes);
    j["mode"] = mode;
    j["skills"] = lib.dir;
    j["seed"] = opt->seed;
    j["first_episode"] = opt->first_episode;
    j["skill_step_limit"] = opt->scheduler.skill_step_limit;
    j["max_retries"] = opt->scheduler.max_retries;
    j["gamma"] = scheduler.gamma();
    if (video) j["video"] = video->path();
    std::ostringstream human;
    human << fmt::format("run: {} ({}): success {} over {} episodes", opt->command, mode, Percent(result.success()),
                         opt->episodes);
    for (const auto& [kind, n] : result.failures()) human << fmt::format("; {} {}", n, kind);
    human << "\n";
    if (opt->episodes == 1) {
      const skills::ScheduledEpisode& e = result.episodes.front();
      for (size_t t = 0; t < e.steps.size(); ++t) {
        const skills::ScheduledStep& s = e.steps[t];
        std::string events;
        for (auto ev : s.events) events += " " + skills::ScheduleEventName(ev);
        human << fmt::format("  step {}: {} (VLM {:.2f}){}\n", t + 1, CaptionText(plan.subgoals[s.subgoal]),
                             s.scores[s.subgoal], events);
      }
      human << "  ended: " << skills::ScheduleEndName(e.end) << "\n";
    }
    if (video) human << "video: " << video->path() << "\n";
    PrintResult(global, j, human.str());
  });
}

}  // namespace lcagent::cli

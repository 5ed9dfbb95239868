// `lcagent train-skills`: one policy for the sub-goal skills (agent/skill_run.h), in SKILLS/.
#include <memory>
#include <sstream>

#include <fmt/format.h>
#include <nlohmann/json.hpp>
#include <spdlog/spdlog.h>

#include "skills/skill_run.h"
#include "cli/agent_options.h"
#include "cli/commands.h"
#include "cli/config_file.h"
#include "cli/logging.h"
#include "core/error.h"
#include "core/progress.h"

namespace lcagent::cli {
namespace {

// "grasp_red" -> "grasp R", "red_on_blue" -> "R/B": narrow table columns.
std::string ShortName(const Caption& c) {
  auto letter = [](Color col) { return std::string(1, static_cast<char>(std::toupper(ColorName(col)[0]))); };
  if (c.kind == CaptionKind::kGrasping) return "grasp " + letter(c.object);
  return letter(c.object) + " on " + letter(c.support);
}

std::string TableHeader(const std::vector<Caption>& skills) {
  std::string h = fmt::format("{:>5} {:>8}", "round", "steps");
  for (const Caption& c : skills) h += fmt::format(" {:>7}", ShortName(c));
  return h + fmt::format(" {:>6} {:>6}", "mean", "min");
}

std::string TableRow(const agent::RoundMetrics& m) {
  std::string r = fmt::format("{:>5} {:>8}", m.round, m.env_steps);
  for (double v : m.success) r += fmt::format(" {:>7}", Percent(v));
  return r + fmt::format(" {:>6} {:>6}", Percent(m.eval_success), Percent(m.min_success));
}

}  // namespace

void AddTrainSkillsCommand(CLI::App& app, const GlobalOptions& global) {
  struct Options {
    skills::SkillsConfig config = skills::DefaultSkillsConfig();
    std::string rewards = "vlm";
    std::string out, resume;
    int64_t steps = 0;
  };
  auto opt = std::make_shared<Options>();
  agent::AgentConfig& c = opt->config.agent;
  c.max_env_steps = 40000;
  c.eval_episodes = 30;
  // Nine goals share every minibatch: twice the task run's BC steps per round (chosen, not tuned).
  c.bc_steps = 64;
  CLI::App* sub = app.add_subcommand(
      "train-skills", "Train one policy for the 9 sub-goal skills by hindsight relabeling in language (paper 5.3)");
  sub->add_option("--skills", opt->config.skills, "The skills: all, or captions separated by ';'")->capture_default_str();
  sub->add_option("--rewards", opt->rewards,
                  "vlm (the VLM relabels every caption it detects), oracle (the annotator does) or env (each episode "
                  "only teaches its own skill: no hindsight)")
      ->capture_default_str();
  sub->add_option("--steps", opt->steps, "Training env-step budget (default 40000; with --resume: the new budget)");
  sub->add_option("--horizon", c.env.horizon, "Step limit of a skill's training and evaluation episodes")
      ->capture_default_str()->check(CLI::PositiveNumber);
  AddAgentOptions(*sub, c, false);
  sub->add_option("--store", c.store,
                  "Lifelong store: its episodes are extracted for every skill first, and every round is appended");
  AddReuseOption(*sub, c.reuse, "With --store: extract from the store at the start (on when it holds episodes)");
  sub->add_option("--out", opt->out, "Skills directory to create (must not exist)");
  sub->add_option("--resume", opt->resume, "Continue the skills in this directory from their last checkpoint");
  AddJsonFlag(*sub, global);
  sub->footer("--eval-episodes is per skill (default 30); --target-success stops once every skill reaches it.");
  AddConfigFileOptions(*sub);
  sub->callback([opt, sub, &global] {
    if (opt->out.empty() == opt->resume.empty()) {
      throw Error("give exactly one of --out SKILLS (new skills) or --resume SKILLS (continue them)");
    }
    std::unique_ptr<skills::SkillRun> run;
    if (!opt->resume.empty()) {
      run = skills::SkillRun::Resume(opt->resume, opt->steps);
    } else {
      opt->config.agent.rewards = agent::ParseRewardSource(opt->rewards);
      if (opt->steps > 0) opt->config.agent.max_env_steps = opt->steps;
      run = skills::SkillRun::Create(opt->config, opt->out);
      WriteCommandConfig(*sub, run->dir());
    }
    const agent::AgentConfig& cfg = run->config().agent;
    LogToRunDirectory(run->dir());
    spdlog::info("{} skills | rewards {} | seed {} | {} actors | budget {} env steps | {}", run->skills().size(),
                 agent::RewardSourceName(cfg.rewards), cfg.seed, cfg.actors, cfg.max_env_steps, run->dir());
    spdlog::info("goals: caption embeddings centred on the vocabulary's mean (raw mean pairwise cosine {:.3f})",
                 run->mean_caption_cosine());
    if (!global.quiet) spdlog::info("greedy success per skill ({} episodes each):\n{}", cfg.eval_episodes, TableHeader(run->skills()));
    ProgressLine progress("train-skills", !global.quiet);
    const int64_t steps_before = run->history().empty() ? 0 : run->history().back().env_steps;
    while (!run->Finished()) {
      const agent::RoundMetrics m = run->Step();
      if (m.round == 0 && run->extraction().shards > 0) {
        const agent::ExtractionStats& x = run->extraction();
        spdlog::info("extracted from the store: {} episodes in {} shards: {} prefixes, {} samples, {:.1f} s",
                     x.episodes, x.shards, x.prefixes, x.samples, x.total_s);
      }
      if (!global.quiet) spdlog::info("{}", TableRow(m));
      progress.Update(fmt::format("round {} | {}/{} env steps{} | buffer {} | relabeled rewards {} (precision {}) | "
                                  "mean success {} (min {}) | {:.0f} steps/s",
                                  m.round, m.env_steps, cfg.max_env_steps,
                                  EtaSuffix(double(m.env_steps - steps_before), double(cfg.max_env_steps - steps_before),
                                          progress.Elapsed()),
                                  m.buffer_samples, m.subgoal_rewards,
                                  Percent(m.reward_precision), Percent(m.eval_success), Percent(m.min_success),
                                  m.steps_per_s),
                      true);
    }
    const agent::RoundMetrics& last = run->history().back();
    progress.Finish(fmt::format("done: round {}, {} env steps, mean success {} (min {})", last.round, last.env_steps,
                                Percent(last.eval_success), Percent(last.min_success)));
    nlohmann::json per = nlohmann::json::object();
    for (size_t g = 0; g < run->skills().size(); ++g) {
      // env steps at which the skill first reached 90% greedy success (-1: not yet)
      int64_t at90 = -1;
      for (const auto& m : run->history()) {
        if (at90 < 0 && m.success[g] >= 0.9) at90 = m.env_steps;
      }
      per[skills::SkillSlug(run->skills()[g])] = {{"caption", CaptionText(run->skills()[g])},
                                                 {"success", last.success[g]}, {"steps_to_90", at90}};
    }
    const nlohmann::json j = {{"skills_dir", run->dir()}, {"rewards", agent::RewardSourceName(cfg.rewards)},
                              {"seed", cfg.seed}, {"round", last.round}, {"env_steps", last.env_steps},
                              {"mean_success", last.eval_success}, {"min_success", last.min_success},
                              {"eval_episodes_per_skill", cfg.eval_episodes}, {"wall_s", last.wall_s},
                              {"session_seconds", run->session_seconds()}, {"skills", per}};
    std::ostringstream human;
    human << "train-skills: " << last.env_steps << " env steps, " << last.wall_s << " s; greedy success per skill:\n"
          << TableHeader(run->skills()) << "\n" << TableRow(last) << "\n";
    PrintResult(global, j, human.str());
  });
}

}  // namespace lcagent::cli

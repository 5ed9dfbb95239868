// `lcagent sparseness`: random-policy env steps per success of a task, with a confidence interval.
#include <cmath>
#include <sstream>
#include <thread>

#include "cli/commands.h"
#include "cli/env_options.h"
#include "core/progress.h"
#include "env/sparseness.h"

namespace lcagent::cli {

namespace {

template <class Options>
void RunSplitting(const Options& opt, const GlobalOptions& global) {
  SparsenessConfig cfg;
  cfg.task = opt.env.ParsedTask();
  cfg.env = opt.env.Config();
  cfg.threads = opt.threads;
  cfg.seed = opt.env.seed;
  const SplittingLevel level1 = SplittingLevelFor(cfg.task);
  SplittingConfig split;
  split.episodes = opt.episodes;
  split.continuations = opt.continuations;
  ProgressLine progress("sparseness (split)", !global.quiet);
  cfg.progress = [&](int64_t steps, int64_t) { progress.Update(std::to_string(steps) + " steps"); };
  const SplittingResult r = EstimateSparsenessBySplitting(cfg, split, level1.holds);
  progress.Finish("done in " + Sci(r.seconds) + " s");
  nlohmann::json j = {{"task", TaskText(cfg.task)}, {"method", "split"}, {"level1", level1.text},
                      {"episodes", r.episodes}, {"level1_hits", r.level1_hits},
                      {"continuations", r.continuations}, {"continuation_successes", r.continuation_successes},
                      {"p_level1", r.p_level1}, {"p_success_given_level1", r.p_success_given_level1},
                      {"mean_episode_steps", r.mean_episode_steps}, {"steps_per_success", r.steps_per_success},
                      {"ci95_low", r.interval.low}, {"ci95_high", FiniteOrNull(r.interval.high)},
                      {"lower_bound_only", r.continuation_successes == 0},
                      {"log10_steps_per_success", std::log10(r.steps_per_success)},
                      {"total_steps", r.total_steps}, {"seed", cfg.seed}, {"horizon", cfg.env.horizon},
                      {"workspace_half", cfg.env.workspace_half}, {"seconds", r.seconds}};
  std::ostringstream human;
  human << "task: " << TaskText(cfg.task) << " (two-level splitting, level 1: " << level1.text << ")\n"
        << "level 1 reached in " << r.level1_hits << " of " << r.episodes << " random episodes; "
        << r.continuation_successes << " successes in " << r.continuations << " continuations; "
        << r.total_steps << " env steps spent\n";
  if (r.continuation_successes == 0) {
    human << "sparseness: > " << Sci(r.steps_per_success) << " steps per success (no success in the continuations)\n";
  } else {
    human << "sparseness: ~" << Sci(r.steps_per_success) << " steps per success (approx. 95% CI "
          << Sci(r.interval.low) << " .. " << Sci(r.interval.high) << "), order 10^"
          << std::lround(std::log10(r.steps_per_success)) << "\n";
  }
  PrintResult(global, j, human.str());
}

}  // namespace

void AddSparsenessCommand(CLI::App& app, const GlobalOptions& global) {
  struct Options {
    EnvOptions env;
    int64_t steps = 20000;
    int threads = std::max(1u, std::thread::hardware_concurrency());
    std::string method = "direct";
    int64_t episodes = 2000;
    int continuations = 20;
  };
  auto opt = std::make_shared<Options>();
  CLI::App* sub = app.add_subcommand(
      "sparseness", "Measure a task's sparseness: mean env steps a uniform random policy needs per success");
  opt->env.Add(*sub);
  sub->add_option("--steps", opt->steps, "Env steps to spend")->capture_default_str()->check(CLI::PositiveNumber);
  sub->add_option("--threads", opt->threads, "Parallel envs")->capture_default_str()->check(CLI::PositiveNumber);
  sub->add_option("--method", opt->method,
                  "direct: count successes of random episodes; split: two-level splitting for very sparse "
                  "tasks (level 1: some object on another for Triple Stack, grasping the first object for stacks)")
      ->check(CLI::IsMember({"direct", "split"}))
      ->capture_default_str();
  sub->add_option("--episodes", opt->episodes, "split: level-1 random episodes")->capture_default_str();
  sub->add_option("--continuations", opt->continuations, "split: random continuations per level-1 state")
      ->capture_default_str();
  AddJsonFlag(*sub, global);
  sub->callback([opt, &global] {
    if (opt->method == "split") return RunSplitting(*opt, global);
    SparsenessConfig cfg;
    cfg.task = opt->env.ParsedTask();
    cfg.env = opt->env.Config();
    cfg.step_budget = opt->steps;
    cfg.threads = opt->threads;
    cfg.seed = opt->env.seed;
    ProgressLine progress("sparseness", !global.quiet);
    cfg.progress = [&](int64_t steps, int64_t successes) {
      progress.Update(std::to_string(steps) + "/" + std::to_string(opt->steps) + " steps, " +
                      std::to_string(successes) + " successes, " + Sci(steps / progress.Elapsed()) + " steps/s");
    };
    const SparsenessResult r = MeasureSparseness(cfg);
    progress.Finish("done in " + Sci(r.seconds) + " s");
    nlohmann::json j = {{"task", TaskText(cfg.task)},
                        {"steps", r.steps},
                        {"episodes", r.episodes},
                        {"successes", r.successes},
                        {"steps_per_success", r.steps_per_success},
                        {"ci95_low", r.interval.low},
                        {"ci95_high", FiniteOrNull(r.interval.high)},
                        {"lower_bound_only", r.lower_bound_only},
                        {"log10_steps_per_success", std::log10(r.steps_per_success)},
                        {"seed", cfg.seed},
                        {"horizon", cfg.env.horizon},
                        {"workspace_half", cfg.env.workspace_half},
                        {"threads", cfg.threads},
                        {"seconds", r.seconds},
                        {"env_steps_per_second", r.env_steps_per_second}};
    std::ostringstream human;
    human << "task: " << TaskText(cfg.task) << "\n"
          << "random policy: " << r.successes << " successes in " << r.steps << " env steps (" << r.episodes
          << " episodes, horizon " << cfg.env.horizon << ")\n";
    if (r.lower_bound_only) {
      human << "sparseness: > " << Sci(r.interval.low) << " steps per success (95% one-sided bound; no success seen)\n";
    } else {
      human << "sparseness: " << Sci(r.steps_per_success) << " steps per success (95% CI " << Sci(r.interval.low)
            << " .. " << Sci(r.interval.high) << "), order 10^" << std::lround(std::log10(r.steps_per_success)) << "\n";
    }
    PrintResult(global, j, human.str());
  });
}

}  // namespace lcagent::cli

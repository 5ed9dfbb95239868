// `lcagent sparseness`: random-policy env steps per success of a task, with a confidence interval.
#include <cmath>
#include <sstream>
#include <thread>

#include "cli/commands.h"
#include "cli/env_options.h"
#include "core/progress.h"
#include "env/sparseness.h"

namespace lcagent::cli {

void AddSparsenessCommand(CLI::App& app, const GlobalOptions& global) {
  struct Options {
    EnvOptions env;
    int64_t steps = 20000;
    int threads = std::max(1u, std::thread::hardware_concurrency());
  };
  auto opt = std::make_shared<Options>();
  CLI::App* sub = app.add_subcommand(
      "sparseness", "Measure a task's sparseness: mean env steps a uniform random policy needs per success");
  opt->env.Add(*sub);
  sub->add_option("--steps", opt->steps, "Env steps to spend")->capture_default_str()->check(CLI::PositiveNumber);
  sub->add_option("--threads", opt->threads, "Parallel envs")->capture_default_str()->check(CLI::PositiveNumber);
  AddJsonFlag(*sub, global);
  sub->callback([opt, &global] {
    SparsenessConfig cfg;
    cfg.task = opt->env.ParsedTask();
    cfg.env = opt->env.Config();
    cfg.step_budget = opt->steps;
    cfg.threads = opt->threads;
    cfg.seed = opt->env.seed;
    ProgressLine progress("sparseness");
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
                        {"ci95_high", std::isfinite(r.interval.high) ? nlohmann::json(r.interval.high) : nlohmann::json(nullptr)},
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

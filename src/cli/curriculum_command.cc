// `lcagent curriculum`: tasks learned in sequence over one lifelong store (agent/curriculum.h).
#include <memory>

#include <fmt/format.h>
#include <nlohmann/json.hpp>
#include <spdlog/spdlog.h>

#include "agent/curriculum.h"
#include "cli/agent_options.h"
#include "cli/commands.h"
#include "cli/config_file.h"
#include "cli/logging.h"
#include "core/error.h"
#include "core/progress.h"

namespace lcagent::cli {
namespace {

std::string Steps(int64_t v) { return v < 0 ? std::string("-") : std::to_string(v); }

}  // namespace

void AddCurriculumCommand(CLI::App& app, const GlobalOptions& global) {
  struct Options {
    agent::CurriculumSpec spec;
    std::string tasks, rewards = "vlm";
    int64_t steps = 20000;
  };
  auto opt = std::make_shared<Options>();
  CLI::App* sub = app.add_subcommand(
      "curriculum",
      "Learn tasks in sequence over one lifelong store, re-initialising the policy at each task; with --reuse on "
      "each task first extracts what the earlier ones stored (paper, section 5.2)");
  sub->add_option("--tasks", opt->tasks, "Instructions separated by ';', learned in this order")->required();
  sub->add_option("--store", opt->spec.store, "Lifelong store directory (created if missing)")->required();
  sub->add_option("--out", opt->spec.out, "Curriculum directory (re-run the same command to continue it)")->required();
  AddReuseOption(*sub, opt->spec.reuse, "on: extract from the store at the start of each task; off: learn each from scratch");
  sub->add_option("--rewards", opt->rewards, "vlm (ours), env (env reward only) or oracle (annotator)")->capture_default_str();
  sub->add_option("--steps", opt->steps, "Training env-step budget per task")->capture_default_str()->check(CLI::PositiveNumber);
  AddAgentOptions(*sub, opt->spec.base);
  AddJsonFlag(*sub, global);
  AddConfigFileOptions(*sub);
  sub->callback([opt, sub, &global] {
    agent::CurriculumSpec spec = opt->spec;
    spec.tasks = agent::SplitTasks(opt->tasks);
    spec.base.rewards = agent::ParseRewardSource(opt->rewards);
    spec.base.max_env_steps = opt->steps;
    spdlog::info("{} tasks, reuse {}, store {}, seed {}", spec.tasks.size(), spec.reuse ? "on" : "off", spec.store,
                 spec.base.seed);
    ProgressLine progress("curriculum", !global.quiet);
    int current = -1;
    const auto results = agent::RunCurriculum(spec, [&](int task, const std::string& text, const agent::RoundMetrics& m) {
      if (current < 0) WriteCommandConfig(*sub, spec.out);  // the directory exists from the first round on
      if (task != current && current >= 0) progress.Finish(fmt::format("task {} done", current + 1));
      current = task;
      progress.Update(fmt::format("task {}/{} {} | round {} | {} env steps | success {}", task + 1, spec.tasks.size(),
                                  text, m.round, m.env_steps, Percent(m.eval_success)),
                      true);
    });
    if (current >= 0) progress.Finish(fmt::format("task {} done", current + 1));
    std::string table = fmt::format("{:<44} {:>9} {:>10} {:>10} {:>9} {:>9} {:>10}\n", "task", "before", "steps 50%",
                                    "steps 90%", "final", "env steps", "reused");
    nlohmann::json rows = nlohmann::json::array();
    for (const auto& r : results) {
      const std::string reused = r.extraction.is_object()
                                     ? fmt::format("{} pref.", r.extraction.value("prefixes", int64_t(0)))
                                     : std::string("-");
      table += fmt::format("{:<44} {:>9} {:>10} {:>10} {:>9} {:>9} {:>10}\n", r.task, Percent(r.success_before),
                           Steps(r.steps_to_50), Steps(r.steps_to_90), Percent(r.final_success), r.env_steps, reused);
      rows.push_back(r.ToJson());
    }
    PrintResult(global, nlohmann::json{{"out", spec.out}, {"store", spec.store}, {"reuse", spec.reuse}, {"tasks", rows}},
                "curriculum " + spec.out + " (\"before\": greedy success before the task's first env step)\n" + table);
  });
}

}  // namespace lcagent::cli

// `lcagent episode`: the first end-to-end run on a fresh machine — builds the scene, runs one random
// episode with images written as PNG, and measures the grasp task's sparseness.
#include <cmath>
#include <sstream>
#include <thread>

#include "agent/recorded_episode.h"
#include "cli/commands.h"
#include "cli/env_options.h"
#include "core/progress.h"
#include "core/files.h"
#include "env/sparseness.h"

namespace lcagent::cli {

void AddEpisodeCommand(CLI::App& app, const GlobalOptions& global) {
  struct Options {
    EnvOptions env;
    std::string out = "out/episode";
    int64_t sparseness_steps = 3000;
    std::string sparseness_task = "Grasp the red object";
  };
  auto opt = std::make_shared<Options>();
  CLI::App* sub = app.add_subcommand(
      "episode", "Run one random episode (PNG frames, MP4, captions) and measure the grasp task's sparseness");
  opt->env.Add(*sub);
  sub->add_option("--out", opt->out, "Output directory")->capture_default_str();
  sub->add_option("--sparseness-steps", opt->sparseness_steps, "Env steps for the sparseness measurement")
      ->capture_default_str();
  sub->add_option("--sparseness-task", opt->sparseness_task, "Task whose sparseness is measured")->capture_default_str();
  AddJsonFlag(*sub, global);
  sub->callback([opt, &global] {
    agent::RecordingSpec spec;
    spec.env = opt->env.Config();
    spec.task = opt->env.ParsedTask();
    spec.seed = opt->env.seed;
    spec.random_steps = spec.env.horizon;
    spec.out_dir = opt->out;
    nlohmann::json j = agent::RecordEpisode(spec);

    SparsenessConfig sc;
    sc.task = ParseTask(opt->sparseness_task);
    sc.env = spec.env;
    sc.step_budget = opt->sparseness_steps;
    sc.threads = std::max(1u, std::thread::hardware_concurrency());
    sc.seed = spec.seed;
    ProgressLine progress("sparseness", !global.quiet);
    sc.progress = [&](int64_t steps, int64_t successes) {
      progress.Update(std::to_string(steps) + "/" + std::to_string(sc.step_budget) + " steps, " +
                      std::to_string(successes) + " successes");
    };
    const SparsenessResult r = MeasureSparseness(sc);
    progress.Finish("done in " + Sci(r.seconds) + " s");
    j["sparseness"] = {{"task", TaskText(sc.task)}, {"steps", r.steps}, {"successes", r.successes},
                       {"steps_per_success", r.steps_per_success}, {"ci95_low", r.interval.low},
                       {"ci95_high", FiniteOrNull(r.interval.high)}};
    nlohmann::json config = {{"command", "episode"}, {"task", TaskText(spec.task)}, {"seed", spec.seed},
                             {"horizon", spec.env.horizon}, {"workspace_half", spec.env.workspace_half},
                             {"sparseness_task", TaskText(sc.task)}, {"sparseness_steps", sc.step_budget}};
    WriteTextFile(opt->out + "/config.json", config.dump(2) + "\n");
    WriteTextFile(opt->out + "/episode.json", j.dump(2) + "\n");

    std::ostringstream human;
    human << "episode: " << TaskText(spec.task) << ", seed " << spec.seed << ", " << (j["steps"].size() - 1)
          << " random steps, " << (j["solved"].get<bool>() ? "solved" : "not solved") << "\n";
    for (const auto& step : j["steps"]) {
      if (!step["captions"].empty()) human << "  step " << step["step"].get<int>() << ": " << step["captions"].dump() << "\n";
    }
    human << "frames: " << opt->out << "/step_NN_{front_left,front_right,both}.png, video: " << opt->out
          << "/episode.mp4\n";
    human << "sparseness of \"" << TaskText(sc.task) << "\": " << Sci(r.steps_per_success)
          << " random env steps per success (" << r.successes << " in " << r.steps << " steps, 95% CI "
          << Sci(r.interval.low) << " .. " << Sci(r.interval.high) << ")\n";
    PrintResult(global, j, human.str());
  });
}

}  // namespace lcagent::cli

// `lcagent bench env`: how fast the environment runs, against MuJoCo's own ceiling.
#include <cstdio>
#include <thread>

#include <spdlog/spdlog.h>

#include "cli/bench_targets.h"
#include "cli/env_options.h"
#include "env/env_throughput.h"
#include "env/stack_env.h"

namespace lcagent::cli {

void AddBenchEnvTarget(CLI::App& bench, const GlobalOptions& global) {
  struct Options {
    EnvOptions env;
    double seconds = 3;
    int threads = 2;
  };
  auto opt = std::make_shared<Options>();
  CLI::App* sub = bench.add_subcommand("env", "Env steps/s with and without rendering, thread scaling, raw mj_step rate");
  opt->env.Add(*sub);
  sub->add_option("--seconds", opt->seconds, "Seconds per measurement")->capture_default_str();
  sub->add_option("--threads", opt->threads, "Thread count for the scaling figure")->capture_default_str();
  AddJsonFlag(*sub, global);
  sub->callback([opt, &global] {
    StackEnvConfig cfg = opt->env.Config();
    cfg.horizon = 1000;  // long episodes so resets do not dominate
    StackEnv prototype(cfg, TripleStackTask());
    spdlog::info("{:.1f} s per measurement...", opt->seconds);
    const double raw = RawStepRate(prototype, opt->seconds);
    const EnvThroughput plain = RunRandomEnvs(prototype, 1, opt->seconds, false, opt->env.seed);
    const EnvThroughput rendered = RunRandomEnvs(prototype, 1, opt->seconds, true, opt->env.seed);
    const EnvThroughput rendered_n = RunRandomEnvs(prototype, opt->threads, opt->seconds, true, opt->env.seed);
    const EnvThroughput plain_n = RunRandomEnvs(prototype, opt->threads, opt->seconds, false, opt->env.seed);
    const double testspeed = TestspeedRate(prototype.config().scene_path);
    const double physics_per_step = static_cast<double>(plain.physics_steps) / plain.env_steps;
    nlohmann::json j = {
        {"raw_mj_step_per_s", raw},
        {"mujoco_testspeed_steps_per_s", testspeed > 0 ? nlohmann::json(testspeed) : nlohmann::json(nullptr)},
        {"env_steps_per_s_no_render_1_thread", plain.env_rate()},
        {"physics_steps_per_s_in_env_1_thread", plain.physics_rate()},
        {"physics_steps_per_env_step", physics_per_step},
        {"env_steps_per_s_rendered_1_thread", rendered.env_rate()},
        {"threads", opt->threads},
        {"env_steps_per_s_rendered_n_threads", rendered_n.env_rate()},
        {"env_steps_per_s_no_render_n_threads", plain_n.env_rate()},
        {"scaling_rendered", rendered_n.env_rate() / rendered.env_rate()},
        {"scaling_no_render", plain_n.env_rate() / plain.env_rate()},
        {"render_ms_per_env_step_2_cameras", 1000.0 * (1.0 / rendered.env_rate() - 1.0 / plain.env_rate())},
        {"cores", std::thread::hardware_concurrency()}};
    char human[1024];
    std::snprintf(human, sizeof(human),
                  "raw mj_step (scene at rest):        %9.0f steps/s (mujoco-testspeed: %.0f)\n"
                  "physics inside env steps:           %9.0f steps/s, %.0f per env step\n"
                  "env steps, no rendering, 1 thread:  %9.1f /s\n"
                  "env steps, 2 cameras, 1 thread:     %9.1f /s (rendering %.2f ms per step)\n"
                  "env steps, 2 cameras, %d threads:    %9.1f /s (x%.2f)\n"
                  "env steps, no rendering, %d threads: %9.1f /s (x%.2f)\n",
                  raw, testspeed, plain.physics_rate(), physics_per_step, plain.env_rate(), rendered.env_rate(),
                  j["render_ms_per_env_step_2_cameras"].get<double>(), opt->threads, rendered_n.env_rate(),
                  j["scaling_rendered"].get<double>(), opt->threads, plain_n.env_rate(), j["scaling_no_render"].get<double>());
    PrintResult(global, j, human);
  });
}

}  // namespace lcagent::cli

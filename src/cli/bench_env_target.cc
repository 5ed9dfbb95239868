// `lcagent bench env`: how fast the environment runs, against MuJoCo's own ceiling on the same states.
#include <cstdio>
#include <functional>
#include <thread>

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include "cli/bench_targets.h"
#include "cli/env_options.h"
#include "core/stats.h"
#include "env/env_throughput.h"
#include "env/stack_env.h"

namespace lcagent::cli {
namespace {

std::string SpreadText(const Spread& s) { return fmt::format("{:8.0f} {:8.0f} {:8.0f}", s.min, s.median, s.max); }

}  // namespace

void AddBenchEnvTarget(CLI::App& bench, const GlobalOptions& global) {
  struct Options {
    EnvOptions env;
    int64_t steps = 500;
    int repeats = 5;
    int threads = 2;
  };
  auto opt = std::make_shared<Options>();
  CLI::App* sub = bench.add_subcommand(
      "env", "Env steps/s with and without rendering, raw mj_step and rendering alone on the same states, thread scaling");
  opt->env.Add(*sub);
  sub->add_option("--steps", opt->steps, "Env steps per thread in every measurement (episodes reset at the horizon)")
      ->capture_default_str()->check(CLI::PositiveNumber);
  sub->add_option("--repeats", opt->repeats, "Timed repeats of every measurement, interleaved, after one warm-up")
      ->capture_default_str()->check(CLI::PositiveNumber);
  sub->add_option("--threads", opt->threads, "Thread count for the scaling figures")
      ->capture_default_str()->check(CLI::Range(2, 64));
  AddJsonFlag(*sub, global);
  sub->callback([opt, &global] {
    const StackEnv prototype(opt->env.Config(), opt->env.ParsedTask());
    const EnvWorkload work{opt->steps, opt->env.seed};
    // The states of one thread's work: raw mj_step and rendering alone are timed on exactly these.
    const VisitedStates states = RecordVisitedStates(prototype, work, 1);
    const double physics_per_step = double(states.physics_steps) / states.env_steps;
    const double observations_per_step = double(states.observations.size()) / states.env_steps;
    // Every arm at 1 and N threads; each repeat runs them all in turn, so a drift of the host hits
    // every arm alike. Repeat 0 warms caches, the allocator and llvmpipe's shaders: not reported.
    struct Arm {
      std::string key, name;
      std::function<double(int threads)> rate;
      std::vector<double> at[2];  // rates at 1 and at N threads
      Spread spread[2];           // ... and their min/median/max
    };
    std::vector<Arm> arms = {
        {"raw_mj_step_per_s", "raw mj_step on the env's states",
         [&](int t) { return RawStepOnStates(prototype, states, t).rate(); }, {}, {}},
        {"renders_per_s", "rendering alone (2 cameras)", [&](int t) { return RenderOnStates(prototype, states, t).rate(); },
         {}, {}},
        {"env_steps_per_s_no_render", "env steps, no rendering",
         [&](int t) { return RunRandomEnvs(prototype, t, work, false).env_rate(); }, {}, {}},
        {"env_steps_per_s_rendered", "env steps, 2 cameras",
         [&](int t) { return RunRandomEnvs(prototype, t, work, true).env_rate(); }, {}, {}},
    };
    spdlog::info("{} env steps per thread ({} physics states, {} observations), {} repeats after a warm-up...",
                 opt->steps, states.physics.size(), states.observations.size(), opt->repeats);
    for (int rep = 0; rep <= opt->repeats; ++rep) {
      for (Arm& arm : arms) {
        for (int i = 0; i < 2; ++i) {
          const double r = arm.rate(i == 0 ? 1 : opt->threads);
          if (rep > 0) arm.at[i].push_back(r);
        }
      }
    }
    nlohmann::json j = {{"steps_per_thread", opt->steps}, {"repeats", opt->repeats}, {"threads", opt->threads},
                        {"horizon", prototype.config().horizon}, {"cores", std::thread::hardware_concurrency()},
                        {"physics_steps_per_env_step", physics_per_step},
                        {"observations_per_env_step", observations_per_step}};
    for (Arm& arm : arms) {
      for (int i = 0; i < 2; ++i) {
        arm.spread[i] = ComputeSpread(arm.at[i]);
        j[arm.key][i == 0 ? "1_thread" : "n_threads"] = SpreadJson(arm.spread[i]);
      }
      j["scaling"][arm.key] = arm.spread[1].median / arm.spread[0].median;
    }
    const Arm &raw = arms[0], &render = arms[1], &plain = arms[2], &rendered = arms[3];
    // Medians: an env step against its parts. The raw arm steps every state the env's physics
    // passed through (plus the teleports' states), so its rate is the env's physics ceiling.
    const double physics_ms = 1000 * physics_per_step / raw.spread[0].median;
    const double render_ms = 1000 * observations_per_step / render.spread[0].median;
    const double plain_ms = 1000 / plain.spread[0].median, rendered_ms = 1000 / rendered.spread[0].median;
    j["ms_per_env_step"] = {{"physics_at_raw_rate", physics_ms}, {"rendering_alone", render_ms},
                            {"env_no_render", plain_ms}, {"env_rendered", rendered_ms}};
    j["env_over_physics"] = plain_ms / physics_ms;
    j["rendered_env_over_physics_plus_rendering"] = rendered_ms / (physics_ms + render_ms);
    const double testspeed = TestspeedRate(prototype.config().scene_path);
    j["mujoco_testspeed_at_rest_steps_per_s"] = testspeed > 0 ? nlohmann::json(testspeed) : nlohmann::json(nullptr);
    std::string human = fmt::format(
        "bench env: {} env steps per thread per measurement (horizon {}, resets included), {} repeats after a "
        "warm-up\n"
        "                                  1 thread: min   median      max | {} threads: min   median      max  scaling\n",
        opt->steps, prototype.config().horizon, opt->repeats, opt->threads);
    for (const Arm& arm : arms) {
      human += fmt::format("  {:<31} {} | {}  x{:.2f}\n", arm.name, SpreadText(arm.spread[0]), SpreadText(arm.spread[1]),
                           arm.spread[1].median / arm.spread[0].median);
    }
    human += fmt::format(
        "  per env step (medians): {:.1f} physics steps = {:.2f} ms at the raw rate; {:.2f} observations = {:.2f} ms "
        "rendering\n"
        "  env step / its physics:                        {:.3f}x ({:.2f} ms)\n"
        "  rendered env step / (physics + rendering):     {:.3f}x ({:.2f} ms)\n"
        "  mujoco-testspeed, scene at rest:               {}\n",
        physics_per_step, physics_ms, observations_per_step, render_ms, plain_ms / physics_ms, plain_ms,
        rendered_ms / (physics_ms + render_ms), rendered_ms,
        testspeed > 0 ? fmt::format("{:.0f} steps/s", testspeed) : std::string("not installed"));
    PrintResult(global, j, human);
  });
}

}  // namespace lcagent::cli

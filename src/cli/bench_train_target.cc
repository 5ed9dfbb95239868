// `lcagent bench train`: the Collect & Infer loop's speed and where its time goes.
#include <algorithm>
#include <filesystem>
#include <memory>
#include <thread>

#include <unistd.h>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <spdlog/spdlog.h>

#include "agent/collect_infer.h"
#include "cli/bench_targets.h"
#include "core/error.h"
#include "core/task.h"
#include "env/env_throughput.h"
#include "env/stack_env.h"

namespace lcagent::cli {

void AddBenchTrainTarget(CLI::App& bench, const GlobalOptions& global) {
  struct Options {
    agent::AgentConfig config;
    std::string rewards = "vlm";
    int rounds = 3;
    double env_seconds = 3;
  };
  auto opt = std::make_shared<Options>();
  opt->config.task = "Stack the red object on the blue object";
  CLI::App* sub = bench.add_subcommand(
      "train", "Collect & Infer speed: env steps/s of the whole loop against the env alone, BC samples/s, time shares");
  sub->add_option("--task", opt->config.task, "Instruction")->capture_default_str();
  sub->add_option("--rewards", opt->rewards, "vlm, env or oracle")->capture_default_str();
  sub->add_option("--rounds", opt->rounds, "Training rounds to time (after the untrained evaluation)")
      ->capture_default_str()->check(CLI::PositiveNumber);
  sub->add_option("--actors", opt->config.actors, "Actor threads")->capture_default_str()->check(CLI::PositiveNumber);
  sub->add_option("--episodes-per-round", opt->config.episodes_per_round, "Episodes per round")->capture_default_str();
  sub->add_option("--bc-steps", opt->config.bc_steps, "BC minibatch steps per round")->capture_default_str();
  sub->add_option("--async-bc", opt->config.async_bc, "BC while the actors collect the next round (actors lag one round)")
      ->capture_default_str();
  sub->add_option("--learner-threads", opt->config.learner_threads, "Torch threads for BC")
      ->capture_default_str()->check(CLI::PositiveNumber);
  sub->add_option("--bc-shards", opt->config.bc.shards, "BC minibatch parts computed on parallel threads")
      ->capture_default_str()->check(CLI::Range(1, 64));
  sub->add_option("--env-seconds", opt->env_seconds,
                  "Seconds of the env-alone measurement, taken before and after the loop (the mean is the reference)")
      ->capture_default_str()->check(CLI::PositiveNumber);
  AddJsonFlag(*sub, global);
  sub->callback([opt, &global] {
    agent::AgentConfig c = opt->config;
    c.rewards = agent::ParseRewardSource(opt->rewards);
    c.max_env_steps = 1LL << 40;
    const std::filesystem::path dir =
        std::filesystem::temp_directory_path() / ("lcagent_bench_train_" + std::to_string(::getpid()));
    std::filesystem::remove_all(dir);
    // The environment alone: as many envs as the loop runs actors, at once, stepping uniform random
    // actions and rendering every observation (what the VLM would see); once before the loop and
    // once after, so drift of the host during the loop shows as the gap between the two.
    const int parallel = std::min<int>(c.actors, std::max(1u, std::thread::hardware_concurrency()));
    const StackEnv env_prototype(c.env, ParseTask(c.task));
    const double env_before = RunRandomEnvs(env_prototype, parallel, opt->env_seconds, true, 12345).env_rate();
    auto run = agent::CollectInferRun::Create(c, dir.string());
    run->Step();  // round 0: evaluation of the untrained policy, not timed
    agent::RoundMetrics sum;
    for (int r = 0; r < opt->rounds; ++r) {
      const agent::RoundMetrics m = run->Step();
      sum.busy_s += m.busy_s;
      sum.collect_s += m.collect_s;
      sum.infer_s += m.infer_s;
      sum.bc_s += m.bc_s;
      sum.eval_s += m.eval_s;
      sum.collect += m.collect;
      spdlog::info("round {}: {:.0f} env steps/s (collect {:.2f} s, infer {:.3f} s, BC {:.2f} s)", m.round,
                   m.steps_per_s, m.collect_s, m.infer_s, m.bc_s);
    }
    run.reset();
    std::filesystem::remove_all(dir);
    const double env_after = RunRandomEnvs(env_prototype, parallel, opt->env_seconds, true, 12345).env_rate();
    const double env_alone = 0.5 * (env_before + env_after);
    const double steps = static_cast<double>(sum.collect.env_steps);
    // T + 1 observations per episode; the rest reused the previous frame's embedding (collector.h).
    const double observations = steps + static_cast<double>(opt->rounds) * c.episodes_per_round;
    const double embedded_share = sum.collect.frames_embedded / observations;
    const double loop_s = sum.busy_s;  // collect + infer + BC, or with async BC collect||BC + infer
    const double actor_s = sum.collect.env_s + sum.collect.render_s + sum.collect.policy_s + sum.collect.embed_s;
    // The env's own rate in this loop: its physics and rendering time, spread over the actors.
    const double env_own = steps / ((sum.collect.env_s + sum.collect.render_s) / c.actors);
    const double bc_samples = static_cast<double>(opt->rounds) * c.bc_steps * c.bc.batch_size;
    const nlohmann::json j = {
        {"task", c.task}, {"rewards", opt->rewards}, {"actors", c.actors}, {"rounds", opt->rounds}, {"async_bc", c.async_bc},
        {"env_steps", sum.collect.env_steps},
        {"loop_env_steps_per_s", steps / loop_s},
        {"collect_env_steps_per_s", steps / sum.collect_s},
        {"env_own_steps_per_s", env_own},
        {"env_alone_steps_per_s", env_alone},
        {"env_alone_before_after", {env_before, env_after}},
        {"env_alone_threads", parallel},
        {"loop_slowdown_vs_env_alone", env_alone / (steps / loop_s)},
        {"loop_slowdown_vs_env_share", env_own / (steps / loop_s)},
        {"observations_embedded_share", embedded_share},
        {"bc_samples_per_s", sum.bc_s > 0 ? bc_samples / sum.bc_s : 0.0},
        {"share", {{"collect", sum.collect_s / loop_s}, {"vlm_scoring_in_infer", sum.infer_s / loop_s},
                   {"bc", sum.bc_s / loop_s}}},
        {"actor_share", {{"env", sum.collect.env_s / actor_s}, {"render", sum.collect.render_s / actor_s},
                         {"vlm_embed", sum.collect.embed_s / actor_s}, {"policy", sum.collect.policy_s / actor_s}}},
        {"eval_s_per_round", sum.eval_s / opt->rounds}};
    PrintResult(global, j,
                fmt::format("bench train ({} rewards, {} actors, {} rounds of {} episodes):\n"
                            "  loop            {:.0f} env steps/s (collection alone {:.0f})\n"
                            "  env alone       {:.0f} env steps/s ({:.0f} before, {:.0f} after; random actions, every observation "
                            "rendered, {} threads at once): loop is {:.2f}x slower\n"
                            "  env's share     {:.0f} env steps/s (the loop's own physics + rendering time / actors): {:.2f}x\n"
                            "  BC              {:.0f} samples/s\n"
                            "  time shares     collect {:.0f}%, VLM scoring {:.1f}%, BC {:.0f}%{}\n"
                            "  inside actors   env {:.0f}%, render {:.0f}%, VLM embed {:.0f}%, policy {:.0f}% "
                            "({:.0f}% of observations rendered + embedded)\n"
                            "  (evaluation, not in the loop rate: {:.1f} s per round)\n",
                            opt->rewards, c.actors, opt->rounds, c.episodes_per_round, steps / loop_s,
                            steps / sum.collect_s, env_alone, env_before, env_after, parallel, env_alone / (steps / loop_s), env_own,
                            env_own / (steps / loop_s),
                            sum.bc_s > 0 ? bc_samples / sum.bc_s : 0.0, 100 * sum.collect_s / loop_s, 100 * sum.infer_s / loop_s,
                            100 * sum.bc_s / loop_s, c.async_bc ? " (async: BC overlaps collection)" : "",
                            100 * sum.collect.env_s / actor_s, 100 * sum.collect.render_s / actor_s,
                            100 * sum.collect.embed_s / actor_s, 100 * sum.collect.policy_s / actor_s, 100 * embedded_share,
                            sum.eval_s / opt->rounds));
  });
}

}  // namespace lcagent::cli

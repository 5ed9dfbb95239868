// `lcagent bench train`: the Collect & Infer loop's speed, where its time goes, and whether it grows.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <memory>
#include <thread>

#include <unistd.h>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <spdlog/spdlog.h>

#include "agent/collect_infer.h"
#include "agent/subgoal_rewards.h"
#include "cli/agent_options.h"
#include "cli/bench_targets.h"
#include "core/error.h"
#include "core/progress.h"
#include "core/stats.h"
#include "core/task.h"
#include "env/env_throughput.h"
#include "env/stack_env.h"

namespace lcagent::cli {
namespace {

// Median of one per-round figure over `rows` (NaN entries skipped; 0 when none is left).
template <class F>
double MedianOf(const std::vector<agent::RoundMetrics>& rows, F figure) {
  std::vector<double> xs;
  for (const auto& m : rows) {
    const double x = figure(m);
    if (!std::isnan(x)) xs.push_back(x);
  }
  return ComputeSpread(xs).median;
}

}  // namespace

void AddBenchTrainTarget(CLI::App& bench, const GlobalOptions& global) {
  struct Options {
    agent::AgentConfig config;
    std::string rewards = "vlm";
    int rounds = 5;
    int64_t steps = 0;
    int64_t env_steps = 1000;
    std::string out;
  };
  auto opt = std::make_shared<Options>();
  opt->config.task = "Stack the red object on the blue object";
  CLI::App* sub = bench.add_subcommand(
      "train", "Collect & Infer speed: the whole loop's env steps/s against the env alone, per-phase times, growth");
  sub->add_option("--task", opt->config.task, "Instruction")->capture_default_str();
  sub->add_option("--rewards", opt->rewards, "vlm, env or oracle")->capture_default_str();
  sub->add_option("--rounds", opt->rounds, "Training rounds to time after round 0 (the untrained evaluation)")
      ->capture_default_str()->check(CLI::PositiveNumber);
  sub->add_option("--steps", opt->steps,
                  "Instead of --rounds: a whole run to this env-step budget, as `lcagent train` runs it (0: --rounds)")
      ->capture_default_str()->check(CLI::NonNegativeNumber);
  AddAgentOptions(*sub, opt->config);
  sub->add_option("--env-steps", opt->env_steps,
                  "Env steps per thread of the env-alone reference, measured before and after the loop")
      ->capture_default_str()->check(CLI::PositiveNumber);
  sub->add_option("--out", opt->out, "Keep the run in this directory (must not exist; default: a temporary one, removed)");
  AddJsonFlag(*sub, global);
  sub->callback([opt, &global] {
    agent::AgentConfig c = opt->config;
    c.rewards = agent::ParseRewardSource(opt->rewards);
    c.max_env_steps = opt->steps > 0 ? opt->steps : (int64_t{1} << 40);
    const bool keep = !opt->out.empty();
    const std::filesystem::path dir =
        keep ? std::filesystem::path(opt->out)
             : std::filesystem::temp_directory_path() / ("lcagent_bench_train_" + std::to_string(::getpid()));
    if (!keep) std::filesystem::remove_all(dir);
    // The environment alone: as many envs as the loop runs actors, at once, stepping uniform random
    // actions through episodes that reset at the horizon, rendering every observation when the
    // reward source renders (the VLM's); once before the loop and once after, so a drift of the
    // host during the loop shows as the gap between the two. A short pass first warms up.
    const bool render = agent::NeedsImages(c.rewards);
    const int parallel = std::min<int>(c.actors, std::max(1u, std::thread::hardware_concurrency()));
    const StackEnv env_prototype(c.env, ParseTask(c.task));
    RunRandomEnvs(env_prototype, parallel, {50, 1}, render);
    const EnvWorkload env_work{opt->env_steps, 12345};
    const double env_before = RunRandomEnvs(env_prototype, parallel, env_work, render).env_rate();
    auto run = agent::CollectInferRun::Create(c, dir.string());
    ProgressLine progress("bench train", !global.quiet);
    std::vector<agent::RoundMetrics> rows;
    for (int r = 0; opt->steps > 0 ? !run->Finished() : r <= opt->rounds; ++r) {
      rows.push_back(run->Step());
      const agent::RoundMetrics& m = rows.back();
      const double done = opt->steps > 0 ? double(m.env_steps) : double(r);
      const double total = opt->steps > 0 ? double(opt->steps) : double(opt->rounds);
      progress.Update(fmt::format("round {} | {} env steps{} | {:.0f} env steps/s so far", m.round, m.env_steps,
                                  EtaSuffix(done, total, progress.Elapsed()), m.env_steps / m.wall_s),
                      true);
    }
    progress.Finish(fmt::format("{} rounds", rows.size() - 1));
    // The last row's wall clock: every round and every checkpoint before it, round 0's evaluation
    // included; only the last checkpoint comes after it.
    const agent::RoundMetrics last = rows.back();
    run.reset();
    if (!keep) std::filesystem::remove_all(dir);
    const double env_after = RunRandomEnvs(env_prototype, parallel, env_work, render).env_rate();
    const double env_alone = 0.5 * (env_before + env_after);
    const double sustained = last.env_steps / last.wall_s;
    // Per training round (round 0 aside): its time since the row before, and its phases.
    std::vector<agent::RoundMetrics> training(rows.begin() + 1, rows.end());
    std::vector<double> round_s, loop_rate;
    for (size_t i = 1; i < rows.size(); ++i) {
      round_s.push_back(rows[i].wall_s - rows[i - 1].wall_s);
      loop_rate.push_back(rows[i].steps_per_s);
    }
    // Does a round's time grow with the run? The last 10 rounds against rounds 2-11.
    double growth = std::nan("");
    if (round_s.size() >= 21) {
      const std::vector<double> early(round_s.begin() + 1, round_s.begin() + 11), late(round_s.end() - 10, round_s.end());
      growth = ComputeSpread(late).median / ComputeSpread(early).median;
    }
    auto eval = [](const agent::RoundMetrics& m) { return m.eval_s > 0 ? m.eval_s : std::nan(""); };
    const nlohmann::json phases = {
        {"collect_s", MedianOf(training, [](const auto& m) { return m.collect_s; })},
        {"collect_env_actor_s", MedianOf(training, [](const auto& m) { return m.collect.env_s; })},
        {"collect_render_actor_s", MedianOf(training, [](const auto& m) { return m.collect.render_s; })},
        {"collect_embed_actor_s", MedianOf(training, [](const auto& m) { return m.collect.embed_s; })},
        {"collect_policy_actor_s", MedianOf(training, [](const auto& m) { return m.collect.policy_s; })},
        {"infer_s", MedianOf(training, [](const auto& m) { return m.infer_s; })},
        {"store_s", MedianOf(training, [](const auto& m) { return m.store_s; })},
        {"bc_s", MedianOf(training, [](const auto& m) { return m.bc_s; })},
        {"eval_s_evaluated_rounds", MedianOf(training, eval)},
        {"checkpoint_s", MedianOf(training, [](const auto& m) { return m.checkpoint_s; })}};
    int64_t evaluated = 0;
    for (const auto& m : training) evaluated += m.eval_s > 0;
    const double bc_samples_per_s = double(c.bc_steps) * c.bc.batch_size / std::max(1e-9, phases["bc_s"].get<double>());
    const Spread round_spread = ComputeSpread(round_s), rate_spread = ComputeSpread(loop_rate);
    // Scale: the learner alone (Infer, BC and the checkpoint of a round, as timed in the loop)
    // against one actor (its physics, rendering, embedding and policy seconds per episode): how
    // many actors one learner keeps up with when they collect while it learns.
    const double learner_s = MedianOf(training, [](const auto& m) {
      return m.infer_s + m.bc_s + (std::isnan(m.checkpoint_s) ? 0.0 : m.checkpoint_s);
    });
    const double actor_s_per_episode = MedianOf(training, [&](const auto& m) {
      return (m.collect.env_s + m.collect.render_s + m.collect.embed_s + m.collect.policy_s) / c.episodes_per_round;
    });
    const double learner_episodes_per_s = c.episodes_per_round / std::max(1e-9, learner_s);
    const double actor_episodes_per_s = 1.0 / std::max(1e-9, actor_s_per_episode);
    const nlohmann::json j = {
        {"task", c.task}, {"rewards", opt->rewards}, {"policy_head", c.policy.head}, {"actors", c.actors},
        {"rounds", training.size()}, {"evaluated_rounds", evaluated}, {"eval_every", c.eval_every},
        {"async_bc", c.async_bc}, {"env_steps", last.env_steps}, {"wall_s", last.wall_s},
        {"sustained_env_steps_per_s", sustained},
        {"env_alone_steps_per_s", env_alone}, {"env_alone_before_after", {env_before, env_after}},
        {"env_alone_threads", parallel}, {"env_alone_rendered", render},
        {"sustained_over_env_alone", sustained / env_alone},
        {"round_s", SpreadJson(round_spread)}, {"loop_env_steps_per_s_without_eval", SpreadJson(rate_spread)},
        {"round_time_growth_last10_over_rounds_2_11", std::isnan(growth) ? nlohmann::json(nullptr) : nlohmann::json(growth)},
        {"phase_medians_per_round", phases}, {"bc_samples_per_s", bc_samples_per_s},
        {"learner_episodes_per_s", learner_episodes_per_s}, {"actor_episodes_per_s", actor_episodes_per_s},
        {"actors_one_learner_keeps_up_with", learner_episodes_per_s / actor_episodes_per_s},
        {"buffer_samples", last.buffer_samples}};
    std::string human = fmt::format(
        "bench train ({} rewards, {} head, {} actors, {} rounds of {} episodes, evaluated every {}):\n"
        "  sustained    {:.0f} env steps/s ({} env steps in {:.1f} s, evaluation, BC and checkpoints included)\n"
        "  env alone    {:.0f} env steps/s ({:.0f} before, {:.0f} after; {} envs at once, random actions, {}): "
        "ratio {:.2f}\n"
        "  per round    {:.2f} / {:.2f} / {:.2f} s (min / median / max); the loop without evaluation "
        "{:.0f} / {:.0f} / {:.0f} env steps/s\n",
        opt->rewards, c.policy.head, c.actors, training.size(), c.episodes_per_round, c.eval_every, sustained,
        last.env_steps, last.wall_s, env_alone, env_before, env_after, parallel,
        render ? "every observation rendered" : "no rendering", sustained / env_alone, round_spread.min,
        round_spread.median, round_spread.max, rate_spread.min, rate_spread.median, rate_spread.max);
    if (!std::isnan(growth)) human += fmt::format("  growth       last 10 rounds / rounds 2-11: {:.2f}x\n", growth);
    human += fmt::format(
        "  medians      collect {:.2f} s (actor-s: env {:.2f}, render {:.2f}, VLM embed {:.2f}, policy {:.2f}), "
        "infer {:.3f} s (store {:.3f}), BC {:.2f} s ({:.0f} samples/s), evaluation {:.2f} s ({} of {} rounds), "
        "checkpoint {:.3f} s\n",
        phases["collect_s"].get<double>(), phases["collect_env_actor_s"].get<double>(),
        phases["collect_render_actor_s"].get<double>(), phases["collect_embed_actor_s"].get<double>(),
        phases["collect_policy_actor_s"].get<double>(), phases["infer_s"].get<double>(), phases["store_s"].get<double>(),
        phases["bc_s"].get<double>(), bc_samples_per_s, phases["eval_s_evaluated_rounds"].get<double>(), evaluated,
        training.size(), phases["checkpoint_s"].get<double>());
    human += fmt::format(
        "  scale        the learner alone (infer + BC + checkpoint) takes {:.0f} episodes/s, one actor makes {:.1f}: "
        "one learner keeps up with {:.0f} actors\n",
        learner_episodes_per_s, actor_episodes_per_s, learner_episodes_per_s / actor_episodes_per_s);
    if (keep) human += "  run          " + dir.string() + "\n";
    PrintResult(global, j, human);
  });
}

}  // namespace lcagent::cli

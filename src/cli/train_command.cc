// `lcagent train`: the Collect & Infer agent on one task, in a run directory (agent/collect_infer.h).
#include <cmath>
#include <memory>

#include <fmt/format.h>
#include <nlohmann/json.hpp>
#include <spdlog/spdlog.h>

#include "agent/collect_infer.h"
#include "agent/mpi_collector.h"
#include "cli/commands.h"
#include "cli/config_flags.h"
#include "cli/logging.h"
#include "core/error.h"
#include "core/progress.h"

namespace lcagent::cli {
namespace {

std::string Percent(double v) { return std::isnan(v) ? "-" : fmt::format("{:.0f}%", 100 * v); }

nlohmann::json RowJson(const agent::RoundMetrics& m) {
  auto f = [](double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); };
  return {{"round", m.round}, {"env_steps", m.env_steps}, {"episodes", m.episodes},
          {"buffer_samples", m.buffer_samples}, {"env_rewards", m.env_rewards},
          {"subgoal_rewards", m.subgoal_rewards}, {"reward_precision", f(m.reward_precision)},
          {"eval_success", f(m.eval_success)}, {"wall_s", m.wall_s}};
}

}  // namespace

void AddTrainCommand(CLI::App& app, const GlobalOptions& global) {
  struct Options {
    agent::AgentConfig config;
    std::string rewards = "vlm";
    std::string out, resume;
    int64_t steps = 0;
  };
  auto opt = std::make_shared<Options>();
  agent::AgentConfig& c = opt->config;
  c.task = "Stack the red object on the blue object";
  CLI::App* sub = app.add_subcommand(
      "train", "Train the language-conditioned policy with Collect & Infer (VLM sub-goal rewards or a baseline)");
  sub->add_option("--task", c.task, "Instruction, in the paper's wording")->capture_default_str();
  sub->add_option("--rewards", opt->rewards, "vlm (ours), env (env reward only: the baseline) or oracle (annotator)")
      ->capture_default_str();
  sub->add_option("--steps", opt->steps, "Training env-step budget (default 20000; with --resume: the new budget)");
  sub->add_option("--actors", c.actors, "Actor threads")->capture_default_str()->check(CLI::PositiveNumber);
  sub->add_option("--episodes-per-round", c.episodes_per_round, "Episodes collected between BC phases (paper: 1000)")
      ->capture_default_str()->check(CLI::PositiveNumber);
  sub->add_option("--bc-steps", c.bc_steps, "BC minibatch steps per round")->capture_default_str();
  sub->add_option("--prefix-decay", c.prefix_decay,
                  "BC weight of a rewarded prefix's samples: decay^(steps before the reward); 1 = the paper's plain prefix")
      ->capture_default_str()->check(CLI::Range(0.0, 1.0));
  sub->add_option("--balance-rewards", c.balance_rewards,
                  "BC minibatches draw each reward source (the env reward, each sub-goal) equally often")
      ->capture_default_str();
  sub->add_option("--env-share", c.env_reward_share,
                  "With --balance-rewards: the env reward's share of each BC minibatch, the sub-goals sharing the rest (0: equal shares)")
      ->capture_default_str()->check(CLI::Range(0.0, 0.99));
  sub->add_option("--plan-order", c.plan_order,
                  "Sub-goals earn rewards only in the plan's order (false: any order, as in the paper)")
      ->capture_default_str();
  sub->add_option("--async-bc", c.async_bc, "BC while the actors collect the next round (actors lag one round)")
      ->capture_default_str();
  sub->add_option("--learner-threads", c.learner_threads, "Torch threads for BC")->capture_default_str()->check(CLI::PositiveNumber);
  sub->add_option("--bc-shards", c.bc.shards, "BC minibatch parts computed on parallel threads (summed in order: the numbers depend on this, not on timing)")
      ->capture_default_str()->check(CLI::Range(1, 64));
  sub->add_option("--batch", c.bc.batch_size, "BC minibatch size")->capture_default_str()->check(CLI::PositiveNumber);
  sub->add_option("--lr", c.bc.learning_rate, "BC Adam learning rate")->capture_default_str();
  sub->add_option("--epsilon", c.act.epsilon, "Exploration: share of uniform random actions")->capture_default_str();
  sub->add_option("--temperature", c.act.temperature, "Exploration: softmax temperature")->capture_default_str();
  sub->add_option("--grid", c.policy.grid, "K of the K x K action grid")->capture_default_str();
  AddFieldFlag(*sub, c.policy, "head", "--policy-head")
      ->capture_default_str()
      ->check(CLI::IsMember(std::vector<std::string>(std::begin(policy::kPolicyHeads), std::end(policy::kPolicyHeads))));
  sub->add_option("--eval-episodes", c.eval_episodes, "Greedy evaluation episodes per round (fixed seeds)")
      ->capture_default_str()->check(CLI::PositiveNumber);
  sub->add_option("--target-success", c.target_success, "Stop once the greedy success rate reaches this (0: never)")
      ->capture_default_str();
  sub->add_option("--vlm", c.vlm_dir, "VLM model directory (default: the embedded assets/models/vlm)");
  AddFieldFlag(*sub, c.planner, "backend", "--planner")->capture_default_str();
  AddFieldFlag(*sub, c.planner, "model", "--planner-model");
  sub->add_option("--seed", c.seed, "Seed of the run")->capture_default_str();
  sub->add_option("--out", opt->out, "Run directory to create (must not exist)");
  sub->add_option("--resume", opt->resume, "Continue the run in this directory from its last checkpoint");
  AddJsonFlag(*sub, global);
  sub->footer("MPI: `mpirun -n 3 lcagent train ...` runs rank 0 as the learner (progress, metrics, checkpoints) and "
              "ranks 1..2 as actors (--actors threads each); the curve equals a thread run's. As root: "
              "mpirun --allow-run-as-root --oversubscribe -n 3 ... (README, Commands).");
  sub->callback([opt, &global] {
    // Under mpirun (agent/mpi_collector.h) rank 0 learns and the other ranks only collect episodes.
    agent::MpiSession mpi;
    if (mpi.rank() > 0) return agent::ServeActorRank();
    const agent::CollectorFactory factory = mpi.size() > 1 ? agent::MpiCollectorFactory() : nullptr;
    if (opt->out.empty() == opt->resume.empty()) {
      throw Error("give exactly one of --out RUN (a new run) or --resume RUN (continue one)");
    }
    std::unique_ptr<agent::CollectInferRun> run;
    if (!opt->resume.empty()) {
      run = agent::CollectInferRun::Resume(opt->resume, opt->steps, factory);
    } else {
      opt->config.rewards = agent::ParseRewardSource(opt->rewards);
      if (opt->steps > 0) opt->config.max_env_steps = opt->steps;
      run = agent::CollectInferRun::Create(opt->config, opt->out, factory);
    }
    const agent::AgentConfig& cfg = run->config();
    std::string plan;
    for (const auto& s : run->subgoals().captions) plan += "\n  - " + CaptionText(s);
    LogToRunDirectory(run->dir());
    spdlog::info("{} | rewards {} | seed {} | {} actors | run {}\nsub-goals:{}", cfg.task,
                 agent::RewardSourceName(cfg.rewards), cfg.seed, cfg.actors, run->dir(), plan);
    if (mpi.size() > 1) spdlog::info("MPI: {} actor ranks x {} actor threads", mpi.size() - 1, cfg.actors);
    ProgressLine progress("train", !global.quiet);
    while (!run->Finished()) {
      const agent::RoundMetrics m = run->Step();
      const std::string status = fmt::format("round {} | {} env steps | buffer {} | env rewards {} | sub-goal rewards {} "
                                             "(precision {}) | success {} | {:.0f} steps/s",
                                             m.round, m.env_steps, m.buffer_samples, m.env_rewards, m.subgoal_rewards,
                                             Percent(m.reward_precision), Percent(m.eval_success), m.steps_per_s);
      spdlog::debug("{}", status);  // the run's log file keeps every round
      progress.Update(status, true);
    }
    const agent::RoundMetrics& last = run->history().back();
    progress.Finish(fmt::format("done: round {}, {} env steps, success {}", last.round, last.env_steps,
                                Percent(last.eval_success)));
    double best = 0;
    int64_t steps_to_target = -1;
    for (const auto& m : run->history()) {
      best = std::max(best, m.eval_success);
      if (steps_to_target < 0 && cfg.target_success > 0 && m.eval_success >= cfg.target_success) {
        steps_to_target = m.env_steps;
      }
    }
    nlohmann::json per = nlohmann::json::object();
    for (const auto& [k, v] : run->rewards_per_subgoal()) per[k] = v;
    const nlohmann::json j = {{"run", run->dir()}, {"task", cfg.task}, {"rewards", agent::RewardSourceName(cfg.rewards)},
                              {"seed", cfg.seed}, {"final", RowJson(last)}, {"best_success", best},
                              {"steps_to_target", steps_to_target}, {"rewards_per_subgoal", per},
                              {"session_seconds", run->session_seconds()}};
    PrintResult(global, j,
                fmt::format("train: {} env steps, greedy success {} (best {}), {} env rewards, {} sub-goal rewards; "
                            "metrics in {}/metrics.csv\n",
                            last.env_steps, Percent(last.eval_success), Percent(best), last.env_rewards,
                            last.subgoal_rewards, run->dir()));
  });
}

}  // namespace lcagent::cli

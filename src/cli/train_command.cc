// `lcagent train`: the Collect & Infer agent on one task, in a run directory (agent/collect_infer.h).
#include <algorithm>
#include <cmath>
#include <memory>

#include <fmt/format.h>
#include <nlohmann/json.hpp>
#include <spdlog/spdlog.h>

#include "agent/collect_infer.h"
#include "agent/mpi_collector.h"
#include "cli/agent_options.h"
#include "cli/commands.h"
#include "cli/config_file.h"
#include "cli/config_flags.h"
#include "cli/logging.h"
#include "core/error.h"
#include "core/progress.h"

namespace lcagent::cli {
namespace {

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
  AddAgentOptions(*sub, c);
  sub->add_option("--store", c.store,
                  "Lifelong store: every episode is appended to it, and the run first extracts from it what its "
                  "sub-goals and env reward find there (created if missing)");
  AddReuseOption(*sub, c.reuse, "With --store: extract from the store at the start (on when it holds episodes)");
  sub->add_option("--out", opt->out, "Run directory to create (must not exist)");
  sub->add_option("--resume", opt->resume, "Continue the run in this directory from its last checkpoint");
  AddJsonFlag(*sub, global);
  sub->footer("MPI: `mpirun -n 3 lcagent train ...` runs rank 0 as the learner (progress, metrics, checkpoints) and "
              "ranks 1..2 as actors (--actors threads each); the curve equals a thread run's. As root: "
              "mpirun --allow-run-as-root --oversubscribe -n 3 ... (README, Commands).");
  AddConfigFileOptions(*sub);
  sub->callback([opt, sub, &global] {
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
      WriteCommandConfig(*sub, run->dir());
    }
    mpi.SetDeathMessage("train", "Nothing the run finished is lost: continue the same curve with the same mpirun "
                                 "options and `lcagent train --resume " + run->dir() +
                                 "` (the round in flight is collected again).");
    const agent::AgentConfig& cfg = run->config();
    std::string plan;
    for (const auto& s : run->subgoals().captions) plan += "\n  - " + CaptionText(s);
    LogToRunDirectory(run->dir());
    spdlog::info("{} | rewards {} | seed {} | {} actors | run {}\nsub-goals:{}", cfg.task,
                 agent::RewardSourceName(cfg.rewards), cfg.seed, cfg.actors, run->dir(), plan);
    if (mpi.size() > 1) spdlog::info("MPI: {} actor ranks x {} actor threads", mpi.size() - 1, cfg.actors);
    if (!cfg.store.empty()) spdlog::info("store {} (reuse {})", cfg.store, cfg.reuse ? "on" : "off");
    ProgressLine progress("train", !global.quiet);
    // The ETA counts this session's env steps only (a resumed run's earlier ones took no time here).
    const int64_t steps_before = run->history().empty() ? 0 : run->history().back().env_steps;
    while (!run->Finished()) {
      const agent::RoundMetrics m = run->Step();
      if (m.round == 0 && run->extraction().unreadable_shards > 0) {
        spdlog::warn("{} shards of the store could not be read and were skipped; lcagent store verify {} tells why",
                     run->extraction().unreadable_shards, cfg.store);
      }
      if (m.round == 0 && run->extraction().shards > 0) {
        const agent::ExtractionStats& x = run->extraction();
        spdlog::info("extracted from the store: {} episodes ({} observations) in {} shards: {} prefixes, {} samples "
                     "({} env rewards, {} sub-goal rewards); embeddings: {} cached, {} re-embedded, {} re-rendered; "
                     "{:.1f} s; round 0 success after {} BC steps on them: {}",
                     x.episodes, x.observations, x.shards, x.prefixes, x.samples, x.env_rewards, x.subgoal_rewards,
                     x.from_cache, x.re_embedded, x.re_rendered, x.total_s, cfg.reuse_bc_steps, Percent(m.eval_success));
      }
      const std::string status = fmt::format("round {} | {}/{} env steps{} | buffer {} | env rewards {} | sub-goal "
                                             "rewards {} (precision {}) | success {} | {:.0f} env steps/s",
                                             m.round, m.env_steps, cfg.max_env_steps,
                                             EtaSuffix(double(m.env_steps - steps_before),
                                                     double(cfg.max_env_steps - steps_before), progress.Elapsed()),
                                             m.buffer_samples, m.env_rewards, m.subgoal_rewards,
                                             Percent(m.reward_precision), Percent(m.eval_success),
                                             // this session's rate, evaluation and checkpoints included
                                             double(m.env_steps - steps_before) / std::max(1e-9, progress.Elapsed()));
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
                              {"session_seconds", run->session_seconds()},
                              {"extraction", run->extraction().shards > 0 ? run->extraction().ToJson() : nlohmann::json(nullptr)}};
    PrintResult(global, j,
                fmt::format("train: {} env steps, greedy success {} (best {}), {} env rewards, {} sub-goal rewards; "
                            "metrics in {}/metrics.csv\n",
                            last.env_steps, Percent(last.eval_success), Percent(best), last.env_rewards,
                            last.subgoal_rewards, run->dir()));
  });
}

}  // namespace lcagent::cli

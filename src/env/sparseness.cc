#include "env/sparseness.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <limits>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "core/error.h"
#include "core/parallel.h"
#include "core/rng.h"
#include "env/kind_table.h"

namespace lcagent {
namespace {

struct EpisodeOutcome {
  int64_t index = 0;
  int steps = 0;
  bool success = false;
};

}  // namespace

SparsenessResult MeasureSparseness(const SparsenessConfig& config) {
  if (config.step_budget < 1) throw Error("sparseness: the step budget must be positive");
  if (config.threads < 1) throw Error("sparseness: need at least one thread");
  const auto start = std::chrono::steady_clock::now();
  // One compiled scene, one copy per worker.
  StackEnv prototype(config.env, config.task);

  // Workers claim episode indices from a counter, run them, and push outcomes; the budget is
  // checked against finished steps, so every claimed index below the cut finishes.
  //   counter --> [worker 0 .. worker T-1] --> outcomes (mutex)
  std::atomic<int64_t> next_episode{0}, finished_steps{0}, finished_successes{0};
  std::mutex mu;
  std::vector<EpisodeOutcome> outcomes;
  RunParallel(
      config.threads,
      [&](int, const std::atomic<bool>& failed) {
        StackEnv env(prototype.model(), prototype.config(), config.task);
        while (finished_steps.load() < config.step_budget && !failed) {
          const int64_t k = next_episode.fetch_add(1);
          const uint64_t s = DeriveSeed(config.seed, static_cast<uint64_t>(k));
          // Separate streams for the scene and the actions: the same seed for both would make the
          // random actions land where the cubes spawn.
          std::mt19937_64 rng(DeriveSeed(s, 1));
          env.Reset(s);
          EpisodeOutcome out{k, 0, false};
          while (!env.done()) {
            const StepResult r = env.Step(RandomAction(env.config(), rng));
            ++out.steps;
            out.success = r.solved;
          }
          finished_steps += out.steps;
          finished_successes += out.success;
          std::lock_guard<std::mutex> lock(mu);
          outcomes.push_back(out);
        }
      },
      config.progress ? std::function<void()>([&] {
        config.progress(std::min(finished_steps.load(), config.step_budget), finished_successes.load());
      })
                      : nullptr);

  std::sort(outcomes.begin(), outcomes.end(),
            [](const EpisodeOutcome& a, const EpisodeOutcome& b) { return a.index < b.index; });
  SparsenessResult r;
  for (const EpisodeOutcome& o : outcomes) {
    if (r.steps >= config.step_budget) break;
    r.steps += o.steps;
    r.successes += o.success;
    ++r.episodes;
  }
  const Interval rate = PoissonRateInterval(r.successes, static_cast<double>(r.steps), config.confidence);
  r.lower_bound_only = r.successes == 0;
  r.interval.low = 1.0 / rate.high;
  r.interval.high = r.successes == 0 ? std::numeric_limits<double>::infinity() : 1.0 / rate.low;
  r.steps_per_success = r.successes == 0 ? r.interval.low : static_cast<double>(r.steps) / r.successes;
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  int64_t all_steps = 0;
  for (const EpisodeOutcome& o : outcomes) all_steps += o.steps;
  r.env_steps_per_second = all_steps / r.seconds;
  return r;
}

bool AnyOnTop(const WorldState& s) {
  for (Color a : kAllColors)
    for (Color b : kAllColors)
      if (IsOnTop(s, a, b)) return true;
  return false;
}

SplittingLevel SplittingLevelFor(const Task& task) {
  if (std::optional<SplittingLevel> level = TaskKindEnvOf(task.kind).splitting_level(task)) return *level;
  throw Error("sparseness by splitting needs a task with a level 1 (a stacking task), not '" + TaskText(task) +
              "'; measure grasp tasks directly (--method direct)");
}

SplittingResult EstimateSparsenessBySplitting(const SparsenessConfig& config, const SplittingConfig& split,
                                              const std::function<bool(const WorldState&)>& level1) {
  if (split.episodes < 1 || split.continuations < 1) throw Error("splitting: need episodes and continuations >= 1");
  const auto start = std::chrono::steady_clock::now();
  StackEnv prototype(config.env, config.task);
  const int threads = std::max(1, config.threads);
  struct Level1 {
    int steps = 0;
    bool solved = false;
    std::optional<EnvSnapshot> hit;
    int hit_successes = 0;
  };
  std::vector<Level1> episodes(split.episodes);
  std::atomic<int64_t> steps_spent{0};
  // Phase 1 (episodes) then phase 2 (continuations), each thread taking indices t, t+T, ...
  auto worker = [&](int t) {
    StackEnv env(prototype.model(), prototype.config(), config.task);
    for (int64_t k = t; k < split.episodes; k += threads) {
      const uint64_t s = DeriveSeed(config.seed, static_cast<uint64_t>(k));
      std::mt19937_64 rng(DeriveSeed(s, 1));
      env.Reset(s);
      Level1& e = episodes[k];
      while (!env.done()) {
        const StepResult r = env.Step(RandomAction(env.config(), rng));
        ++e.steps;
        e.solved = r.solved;
        if (!e.hit && !env.done() && level1(env.state())) e.hit = env.Snapshot();
      }
      steps_spent += e.steps;
    }
  };
  auto continue_worker = [&](int t) {
    StackEnv env(prototype.model(), prototype.config(), config.task);
    for (int64_t k = t; k < split.episodes; k += threads) {
      Level1& e = episodes[k];
      if (!e.hit) continue;
      for (int c = 0; c < split.continuations; ++c) {
        env.Restore(*e.hit);
        std::mt19937_64 rng(DeriveSeed(DeriveSeed(config.seed, static_cast<uint64_t>(k)), 100 + c));
        bool solved = false;
        while (!env.done()) {
          solved = env.Step(RandomAction(env.config(), rng)).solved;
          ++steps_spent;
        }
        e.hit_successes += solved;
      }
    }
  };
  RunParallel(threads, [&](int t, const std::atomic<bool>&) { worker(t); },
              config.progress ? std::function<void()>([&] { config.progress(steps_spent.load(), 0); }) : nullptr);
  RunParallel(threads, [&](int t, const std::atomic<bool>&) { continue_worker(t); });

  SplittingResult r;
  r.episodes = split.episodes;
  int64_t level1_steps = 0;
  std::vector<double> fractions;
  for (const Level1& e : episodes) {
    level1_steps += e.steps;
    if (!e.hit) continue;
    ++r.level1_hits;
    r.continuations += split.continuations;
    r.continuation_successes += e.hit_successes;
    fractions.push_back(static_cast<double>(e.hit_successes) / split.continuations);
  }
  r.total_steps = steps_spent.load();
  r.mean_episode_steps = static_cast<double>(level1_steps) / r.episodes;
  r.p_level1 = static_cast<double>(r.level1_hits) / r.episodes;
  r.p_success_given_level1 = fractions.empty() ? 0.0 : ComputeMeanStd(fractions).mean;
  r.p_success = r.p_level1 * r.p_success_given_level1;
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (r.p_success > 0) {
    r.steps_per_success = r.mean_episode_steps / r.p_success;
    // Relative variances of the two factors add (independent estimates); interval on log p.
    const double var1 = (1 - r.p_level1) / (r.p_level1 * r.episodes);
    const MeanStd f = ComputeMeanStd(fractions);
    const double var2 = fractions.size() > 1 ? (f.std * f.std / fractions.size()) / (f.mean * f.mean) : 1.0;
    const double half = 1.96 * std::sqrt(var1 + var2);
    r.interval = {r.steps_per_success * std::exp(-half), r.steps_per_success * std::exp(half)};
  } else {
    // No success among the continuations: one-sided bound from the rule of three on level 2.
    const double p2_high = r.continuations > 0 ? 3.0 / r.continuations : 1.0;
    const double p1_high = std::max(r.p_level1, 3.0 / r.episodes);
    r.steps_per_success = r.mean_episode_steps / (p1_high * p2_high);
    r.interval = {r.steps_per_success, std::numeric_limits<double>::infinity()};
  }
  return r;
}

}  // namespace lcagent

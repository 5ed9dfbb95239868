#include "env/sparseness.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <limits>
#include <mutex>
#include <thread>
#include <vector>

#include "core/error.h"
#include "core/rng.h"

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
  std::exception_ptr failure;
  auto worker = [&] {
    try {
      StackEnv env(prototype.model(), prototype.config(), config.task);
      while (finished_steps.load() < config.step_budget) {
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
    } catch (...) {
      std::lock_guard<std::mutex> lock(mu);
      if (!failure) failure = std::current_exception();
      finished_steps = std::numeric_limits<int64_t>::max() / 2;
    }
  };
  std::vector<std::thread> threads;
  for (int t = 0; t < config.threads; ++t) threads.emplace_back(worker);
  if (config.progress) {
    while (finished_steps.load() < config.step_budget) {
      std::this_thread::sleep_for(std::chrono::milliseconds(500));
      config.progress(std::min(finished_steps.load(), config.step_budget), finished_successes.load());
    }
  }
  for (auto& t : threads) t.join();
  if (failure) std::rethrow_exception(failure);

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

}  // namespace lcagent

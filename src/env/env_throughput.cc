#include "env/env_throughput.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <condition_variable>
#include <exception>
#include <memory>
#include <mutex>
#include <random>
#include <thread>
#include <vector>

#include "core/rng.h"
#include "env/renderer.h"
#include "env/sparseness.h"

namespace lcagent {

EnvThroughput RunRandomEnvs(const StackEnv& prototype, int threads, double seconds, bool render, uint64_t seed) {
  using Clock = std::chrono::steady_clock;
  // Guards everything the threads share; it also serialises EGL context creation and destruction,
  // which touch Mesa's per-process state.
  std::mutex mutex;
  EnvThroughput total;
  std::condition_variable started;
  int ready = 0;
  bool go = false;
  Clock::time_point start, deadline, end;
  std::exception_ptr failure;
  // Every env and renderer is built before the clock starts (EGL set-up takes longer than a short
  // measurement); the wall time ends when the last env stops stepping, before the teardown.
  auto worker = [&](int id) {
    std::unique_ptr<StackEnv> env;
    std::unique_ptr<Renderer> renderer;
    try {
      env = std::make_unique<StackEnv>(prototype.model(), prototype.config(), prototype.task());
      if (render) {
        std::lock_guard<std::mutex> lock(mutex);
        renderer = std::make_unique<Renderer>(env->model());
      }
    } catch (...) {
      std::lock_guard<std::mutex> lock(mutex);
      if (!failure) failure = std::current_exception();
    }
    Clock::time_point stop_at;
    bool set_up = false;
    {
      std::unique_lock<std::mutex> lock(mutex);
      ++ready;
      started.notify_all();
      started.wait(lock, [&] { return go; });
      stop_at = deadline;
      set_up = env && !failure;
    }
    int64_t n = 0, physics = 0;
    try {
      if (set_up) {
        std::mt19937_64 rng(DeriveSeed(seed, id));
        const int64_t p0 = env->total_physics_steps();
        // Every env takes at least one step, however loaded the machine: a measurement of a
        // positive budget is never empty (a renderer's first frame can outlast a short budget).
        auto more = [&] { return n == 0 || Clock::now() < stop_at; };
        for (uint64_t episode = 0; seconds > 0 && more(); ++episode) {
          env->Reset(DeriveSeed(seed, 1000 * uint64_t(id) + episode));
          if (renderer) renderer->Render(env->model(), env->data());
          while (!env->done() && more()) {
            env->Step(RandomAction(env->config(), rng));
            if (renderer) renderer->Render(env->model(), env->data());
            ++n;
          }
        }
        physics = env->total_physics_steps() - p0;
      }
    } catch (...) {
      std::lock_guard<std::mutex> lock(mutex);
      if (!failure) failure = std::current_exception();
    }
    std::lock_guard<std::mutex> lock(mutex);
    end = std::max(end, Clock::now());
    total.env_steps += n;
    total.physics_steps += physics;
    renderer.reset();
  };
  std::vector<std::thread> pool;
  for (int t = 0; t < threads; ++t) pool.emplace_back(worker, t);
  {
    std::unique_lock<std::mutex> lock(mutex);
    started.wait(lock, [&] { return ready == threads; });
    start = Clock::now();
    deadline = start + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(seconds));
    end = start;
    go = true;
  }
  started.notify_all();
  for (auto& t : pool) t.join();
  if (failure) std::rethrow_exception(failure);
  total.seconds = std::chrono::duration<double>(end - start).count();
  return total;
}

double RawStepRate(const StackEnv& prototype, double seconds) {
  StackEnv env(prototype.model(), prototype.config(), prototype.task());
  env.Reset(1);
  MjDataPtr data = MakeData(env.model());
  mj_copyData(data.get(), env.model(), env.data());
  int64_t n = 0;
  const auto start = std::chrono::steady_clock::now();
  const auto deadline = start + std::chrono::duration<double>(seconds);
  while (std::chrono::steady_clock::now() < deadline) {
    for (int k = 0; k < 1000; ++k) mj_step(env.model(), data.get());
    n += 1000;
  }
  return n / std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

double TestspeedRate(const std::string& scene) {
  const std::string cmd = "mujoco-testspeed '" + scene + "' 20000 1 2>/dev/null";
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) return -1;
  char line[256];
  double rate = -1;
  while (std::fgets(line, sizeof(line), p)) std::sscanf(line, " Steps per second : %lf", &rate);
  pclose(p);
  return rate;
}

}  // namespace lcagent

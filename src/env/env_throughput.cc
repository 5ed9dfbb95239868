#include "env/env_throughput.h"

#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <exception>
#include <memory>
#include <mutex>
#include <random>
#include <thread>
#include <vector>

#include "core/rng.h"
#include "env/mj_handles.h"
#include "env/renderer.h"
#include "env/sparseness.h"

namespace lcagent {
namespace {

using Clock = std::chrono::steady_clock;

double Seconds(Clock::time_point a, Clock::time_point b) { return std::chrono::duration<double>(b - a).count(); }

// Runs body(id, *state) on `threads` threads that start together once every thread has built its
// state = setup(id). Setup and teardown hold one mutex: they create and destroy EGL contexts,
// which touch Mesa's per-process state. Returns the seconds from the common start to the end of
// the last body; rethrows the first exception of any thread.
template <class Setup, class Body>
double OnThreadsAtOnce(int threads, Setup setup, Body body) {
  std::mutex mutex;
  std::condition_variable started;
  int ready = 0;
  bool go = false;
  Clock::time_point start, end;
  std::exception_ptr failure;
  auto worker = [&](int id) {
    decltype(setup(id)) state;
    {
      std::lock_guard<std::mutex> lock(mutex);
      try {
        state = setup(id);
      } catch (...) {
        if (!failure) failure = std::current_exception();
      }
    }
    bool run = false;
    {
      std::unique_lock<std::mutex> lock(mutex);
      ++ready;
      started.notify_all();
      started.wait(lock, [&] { return go; });
      run = state && !failure;
    }
    try {
      if (run) body(id, *state);
    } catch (...) {
      std::lock_guard<std::mutex> lock(mutex);
      if (!failure) failure = std::current_exception();
    }
    std::lock_guard<std::mutex> lock(mutex);
    end = std::max(end, Clock::now());
    state.reset();
  };
  std::vector<std::thread> pool;
  for (int t = 0; t < threads; ++t) pool.emplace_back(worker, t);
  {
    std::unique_lock<std::mutex> lock(mutex);
    started.wait(lock, [&] { return ready == threads; });
    start = end = Clock::now();
    go = true;
  }
  started.notify_all();
  for (auto& t : pool) t.join();
  if (failure) std::rethrow_exception(failure);
  return Seconds(start, end);
}

// The random-action episodes of `work` on `env`; calls observe() after every reset and step.
// Returns the resets (episodes begun).
template <class Observe>
int64_t RunWorkload(StackEnv& env, const EnvWorkload& work, Observe observe) {
  int64_t n = 0, resets = 0;
  for (uint64_t episode = 0; n < work.steps; ++episode) {
    const uint64_t reset_seed = DeriveSeed(work.seed, episode);
    env.Reset(reset_seed);
    ++resets;
    observe();
    std::mt19937_64 rng(DeriveSeed(reset_seed, 1));  // as the collectors seed an episode's actions
    while (!env.done() && n < work.steps) {
      env.Step(RandomAction(env.config(), rng));
      observe();
      ++n;
    }
  }
  return resets;
}

struct EnvAndRenderer {
  std::unique_ptr<StackEnv> env;
  std::unique_ptr<Renderer> renderer;
};

}  // namespace

EnvThroughput RunRandomEnvs(const StackEnv& prototype, int threads, const EnvWorkload& work, bool render) {
  EnvThroughput total;
  std::mutex mutex;
  total.seconds = OnThreadsAtOnce(
      threads,
      [&](int id) {
        auto s = std::make_unique<EnvAndRenderer>();
        s->env = std::make_unique<StackEnv>(prototype.model(), prototype.config(), prototype.task());
        if (render) s->renderer = std::make_unique<Renderer>(s->env->model(), RenderConfig{}, /*slot=*/id);
        return s;
      },
      [&](int, EnvAndRenderer& s) {
        const int64_t p0 = s.env->total_physics_steps();
        const int64_t resets = RunWorkload(*s.env, work, [&] {
          if (s.renderer) s.renderer->Render(s.env->model(), s.env->data());
        });
        std::lock_guard<std::mutex> lock(mutex);
        total.env_steps += work.steps;
        total.physics_steps += s.env->total_physics_steps() - p0;
        total.resets += resets;
      });
  return total;
}

namespace {

// The fields of mjData and mjModel that decide what mj_step computes from a state of this scene,
// listed once for saving and loading: f(array, count) for each mjtNum array, flags(array, count)
// for the grasp welds' on/off bytes.
template <class Model, class Data, class F, class Flags>
void VisitStepInputs(Model* m, Data* d, F f, Flags flags) {
  f(d->qpos, m->nq);
  f(d->qvel, m->nv);
  f(d->act, m->na);
  f(d->ctrl, m->nu);
  f(d->mocap_pos, 3 * m->nmocap);
  f(d->mocap_quat, 4 * m->nmocap);
  f(d->qacc_warmstart, m->nv);
  f(&d->time, 1);
  flags(m->eq_active, m->neq);
  f(m->eq_data, m->neq * mjNEQDATA);
}

void SaveStepInputs(const mjModel* m, const mjData* d, std::vector<double>& out) {
  out.clear();
  VisitStepInputs(
      m, d, [&](const mjtNum* p, int n) { out.insert(out.end(), p, p + n); },
      [&](const mjtByte* p, int n) { out.insert(out.end(), p, p + n); });
}

void LoadStepInputs(const std::vector<double>& in, mjModel* m, mjData* d) {
  const double* p = in.data();
  VisitStepInputs(
      m, d,
      [&](mjtNum* dst, int n) {
        std::copy(p, p + n, dst);
        p += n;
      },
      [&](mjtByte* dst, int n) {
        for (int i = 0; i < n; ++i) dst[i] = *p++ != 0.0 ? 1 : 0;
      });
}

}  // namespace

VisitedStates RecordVisitedStates(const StackEnv& prototype, const EnvWorkload& work, int physics_every) {
  StackEnv env(prototype.model(), prototype.config(), prototype.task());
  VisitedStates out;
  std::vector<double> scratch;
  env.set_physics_observer(
      [&](const mjModel* m, const mjData* d) {
        SaveStepInputs(m, d, scratch);
        out.physics.push_back(scratch);
      },
      std::max(1, physics_every));
  const int64_t p0 = env.total_physics_steps();
  RunWorkload(env, work, [&] { out.observations.push_back(env.PhysicsState()); });
  out.env_steps = work.steps;
  out.physics_steps = env.total_physics_steps() - p0;
  return out;
}

namespace {

// Calls prepare(k, state) untimed and then timed(state) for every k in [0, n), on `threads` threads
// at once; the slowest thread's time inside timed() and the calls summed over threads.
template <class Setup, class Prepare, class Timed>
TimedCalls TimeEachCall(int threads, size_t n, Setup setup, Prepare prepare, Timed timed) {
  TimedCalls total;
  std::mutex mutex;
  OnThreadsAtOnce(threads, setup, [&](int, auto& state) {
    double inside = 0;
    for (size_t k = 0; k < n; ++k) {
      prepare(k, state);
      const auto t0 = Clock::now();
      timed(state);
      inside += Seconds(t0, Clock::now());
    }
    std::lock_guard<std::mutex> lock(mutex);
    total.count += static_cast<int64_t>(n);
    total.seconds = std::max(total.seconds, inside);
  });
  return total;
}

struct SceneCopy {
  MjModelPtr model;
  MjDataPtr data;
};

}  // namespace

TimedCalls RawStepOnStates(const StackEnv& prototype, const VisitedStates& states, int threads) {
  return TimeEachCall(
      threads, states.physics.size(),
      [&](int) {
        auto s = std::make_unique<SceneCopy>();
        s->model = CopyModel(prototype.model());
        s->data = MakeData(s->model.get());
        return s;
      },
      [&](size_t k, SceneCopy& s) { LoadStepInputs(states.physics[k], s.model.get(), s.data.get()); },
      [](SceneCopy& s) { mj_step(s.model.get(), s.data.get()); });
}

TimedCalls RenderOnStates(const StackEnv& prototype, const VisitedStates& states, int threads) {
  return TimeEachCall(
      threads, states.observations.size(),
      [&](int id) {
        auto s = std::make_unique<EnvAndRenderer>();
        s->env = std::make_unique<StackEnv>(prototype.model(), prototype.config(), prototype.task());
        s->renderer = std::make_unique<Renderer>(s->env->model(), RenderConfig{}, /*slot=*/id);
        return s;
      },
      [&](size_t k, EnvAndRenderer& s) { s.env->SetPhysicsState(states.observations[k]); },
      [](EnvAndRenderer& s) { s.renderer->Render(s.env->model(), s.env->data()); });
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

// Micro-benchmarks of the environment (Google Benchmark): raw physics, one env step, rendering.
// End-to-end figures with thread scaling are `lcagent bench env`.
#include <random>

#include <benchmark/benchmark.h>

#include "env/renderer.h"
#include "env/sparseness.h"
#include "env/stack_env.h"

namespace lcagent {
namespace {

void BM_MjStep(benchmark::State& state) {
  StackEnv env({}, TripleStackTask());
  env.Reset(1);
  MjDataPtr data = MakeData(env.model());
  mj_copyData(data.get(), env.model(), env.data());
  for (auto _ : state) mj_step(env.model(), data.get());
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_MjStep);

void BM_RandomEnvStep(benchmark::State& state) {
  StackEnvConfig cfg;
  cfg.horizon = 1000000;
  StackEnv env(cfg, TripleStackTask());
  env.Reset(1);
  std::mt19937_64 rng(2);
  for (auto _ : state) env.Step(RandomAction(env.config(), rng));
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_RandomEnvStep);

void BM_RenderTwoCameras(benchmark::State& state) {
  StackEnv env({}, TripleStackTask());
  env.Reset(1);
  Renderer renderer(env.model());
  for (auto _ : state) benchmark::DoNotOptimize(renderer.Render(env.model(), env.data()));
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_RenderTwoCameras);

}  // namespace
}  // namespace lcagent

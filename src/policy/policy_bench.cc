#include "policy/policy_bench.h"

#include <array>
#include <random>

#include <torch/torch.h>

#include "core/call_rate.h"
#include "policy/bc_trainer.h"
#include "policy/policy_actor.h"

namespace lcagent::policy {
namespace {

// States with the three objects and the tool at random workspace positions, nothing held.
torch::Tensor RandomStates(int64_t n, const PolicyConfig& c, torch::Generator& gen) {
  torch::Tensor s = torch::zeros({n, kPolicyStateSize});
  s.narrow(1, 0, 12).uniform_(-0.7 * c.workspace_half, 0.7 * c.workspace_half, gen);
  for (int z : {2, 5, 8}) s.select(1, z).fill_(0.025);
  s.select(1, 11).fill_(0.16);
  return s;
}

}  // namespace

PolicyBenchResult RunPolicyBench(const PolicyBenchConfig& cfg) {
  torch::manual_seed(cfg.seed);
  torch::Generator gen = torch::make_generator<torch::CPUGeneratorImpl>(cfg.seed);
  const PolicyConfig& c = cfg.policy;
  PolicyNet net = MakePolicyNet(c, cfg.seed);
  PolicyBenchResult r;
  for (const auto& p : net->parameters()) r.parameters += p.numel();

  {
    const PolicyActor actor(net);
    const torch::Tensor goal = torch::randn({c.goal_dim}, gen);
    const torch::Tensor state = RandomStates(1, c, gen);
    std::array<float, kPolicyStateSize> row{};
    for (int i = 0; i < kPolicyStateSize; ++i) row[std::size_t(i)] = state[0][i].item<float>();
    std::mt19937_64 rng(cfg.seed);
    const ActConfig act;
    const CallRate a = MeasureCallRate(cfg.seconds, 10, [&] { actor.Act(goal, row, act, rng); });
    r.act_us = 1e6 / a.calls_per_s;
    r.act_cpu_us = 1e6 * a.cpu_s_per_call;
    const torch::Tensor goals = goal.unsqueeze(0);
    r.torch_forward_us = 1e6 / MeasureCallRate(cfg.seconds, 10, [&] { actor.Logits(goals, state); }).calls_per_s;
  }

  BcTrainer trainer(net, cfg.bc);
  const int64_t b = cfg.bc.batch_size;
  const torch::Tensor goals = torch::randn({b, c.goal_dim}, gen);
  const torch::Tensor states = RandomStates(b, c, gen);
  const torch::Tensor cells = torch::randint(0, int64_t(c.grid) * c.grid, {b}, gen, torch::kInt64);
  r.bc_samples_per_s = double(b) * MeasureCallRate(cfg.seconds, 1, [&] { trainer.Step(goals, states, cells); }).calls_per_s;
  return r;
}

}  // namespace lcagent::policy

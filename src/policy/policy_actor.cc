#include "policy/policy_actor.h"

#include <cmath>
#include <string>
#include <vector>

#include <torch/torch.h>

#include "core/error.h"

namespace lcagent::policy {
namespace {

// A uniform double in [0, 1) from 53 random bits (fixed across standard libraries, unlike
// std::uniform_real_distribution).
double Uniform01(std::mt19937_64& rng) { return double(rng() >> 11) * 0x1.0p-53; }

}  // namespace

int SampleCell(const float* logits, int cells, const ActConfig& act, std::mt19937_64& rng) {
  if (cells <= 0) throw Error("policy actor: no cells to sample from");
  int best = 0;
  for (int i = 1; i < cells; ++i)
    if (logits[i] > logits[best]) best = i;
  if (act.greedy) return best;
  if (!(act.temperature > 0.0)) throw Error("policy actor: temperature must be positive, got " + std::to_string(act.temperature));
  if (!(act.epsilon >= 0.0 && act.epsilon <= 1.0)) {
    throw Error("policy actor: epsilon must lie in [0, 1], got " + std::to_string(act.epsilon));
  }
  if (act.epsilon > 0.0 && Uniform01(rng) < act.epsilon) {
    return std::min(cells - 1, static_cast<int>(Uniform01(rng) * cells));
  }
  // Inverse-CDF sampling of softmax(logits / T), shifted by the max for stability.
  thread_local std::vector<double> weights;
  weights.resize(static_cast<std::size_t>(cells));
  const double top = logits[best];
  double total = 0.0;
  for (int i = 0; i < cells; ++i) {
    const double wi = std::exp((double(logits[i]) - top) / act.temperature);
    weights[static_cast<std::size_t>(i)] = wi;
    total += wi;
  }
  if (!std::isfinite(total)) throw Error("policy actor: logits are not finite");
  const double u = Uniform01(rng) * total;
  double acc = 0.0;
  for (int i = 0; i < cells; ++i) {
    acc += weights[static_cast<std::size_t>(i)];
    if (u < acc) return i;
  }
  return best;  // rounding at the very top of the CDF
}

PolicyActor::PolicyActor(const PolicyNet& net) : net_(ClonePolicyNet(net).ptr()) {
  net_->eval();
  for (auto& p : net_->parameters()) p.set_requires_grad(false);
  kernel_ = std::make_shared<const PolicyKernel>(*net_);
}

torch::Tensor PolicyActor::Logits(const torch::Tensor& goals, const torch::Tensor& states) const {
  torch::NoGradGuard no_grad;
  return net_->forward(goals, states);
}

int PolicyActor::Act(const torch::Tensor& goal, const std::array<float, kPolicyStateSize>& state, const ActConfig& act,
                     std::mt19937_64& rng) const {
  const PolicyConfig& c = net_->config;
  if (!goal.defined() || goal.dim() != 1 || goal.size(0) != c.goal_dim) {
    throw Error("policy actor: goal must be [" + std::to_string(c.goal_dim) + "]");
  }
  // The plain-C++ forward (policy_kernel.h): net_->forward's function to float rounding, at a
  // fifth of its cost for one state.
  const torch::Tensor g = goal.to(torch::kFloat32).contiguous();
  thread_local PolicyKernel::Scratch scratch;
  thread_local std::vector<float> logits;
  kernel_->Logits(g.data_ptr<float>(), state, logits, scratch);
  return SampleCell(logits.data(), c.grid * c.grid, act, rng);
}

const PolicyConfig& PolicyActor::config() const { return net_->config; }

}  // namespace lcagent::policy

// An immutable, frozen copy of the policy for actor threads: one action cell per call.
//
// Built once per published weight snapshot (a deep copy in eval mode, never trained) and shared
// by every actor thread; Act and Logits are const and safe to call concurrently (they only read
// the weights; NoGradGuard is thread-local). Act runs the plain-C++ PolicyKernel (policy_kernel.h:
// the same function to float rounding, without libtorch's per-op dispatch); Logits runs the torch
// network.
// Callers set torch::set_num_threads(1) in their own threads; nothing here changes threading.
//
// The kernel exists because it is several times faster per call than the torch forward;
// `lcagent bench policy` measures both (README).
//
// Sampling (deterministic in the caller's rng; no torch RNG):
//   greedy              argmax of the logits (lowest index on ties)
//   else, prob epsilon  a uniform cell
//   else                a sample from softmax(logits / temperature)
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <random>

#include <torch/types.h>

#include "policy/policy_kernel.h"
#include "policy/policy_net.h"

namespace lcagent::policy {

// A frozen policy snapshot for actors.
class PolicyActor {
 public:
  // Deep copy (clone) of `net`, put in eval mode; the original is never touched again.
  explicit PolicyActor(const PolicyNet& net);

  // One action cell for one state; thread-safe (const, NoGradGuard). Deterministic in rng.
  // goal: [goal_dim] float. Throws lcagent::Error on a wrong goal shape or a bad ActConfig.
  int Act(const torch::Tensor& goal, const std::array<float, kPolicyStateSize>& state, const ActConfig& act,
          std::mt19937_64& rng) const;

  // Batched logits: goals [B, goal_dim], states [B, 15] -> [B, K*K]; thread-safe.
  torch::Tensor Logits(const torch::Tensor& goals, const torch::Tensor& states) const;

  // The snapshot's architecture.
  const PolicyConfig& config() const;
  // The frozen network (read-only: for shipping the snapshot's weights, e.g. to MPI actor ranks).
  const PolicyNetImpl& net() const { return *net_; }

 private:
  std::shared_ptr<PolicyNetImpl> net_;
  std::shared_ptr<const PolicyKernel> kernel_;  // Act's forward, built from net_
};

// A cell drawn from logits (float, K*K values) by the ActConfig rule above; exposed for tests and
// for callers that batch their own forwards.
int SampleCell(const float* logits, int cells, const ActConfig& act, std::mt19937_64& rng);

}  // namespace lcagent::policy

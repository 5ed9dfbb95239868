// The policy's forward for one state in plain C++: what an actor thread calls every env step.
//
// Why. PolicyNetImpl::forward at batch 1 is ~100 small libtorch ops whose dispatch costs more
// than their arithmetic, and actors call it once per env step (README, "The agent", has the
// measured shares: `lcagent bench train`, `lcagent bench policy`). This kernel copies the
// weights into flat float arrays once per snapshot and computes the same function with loops.
//
// Same function, not the same bits: the architecture is PolicyNetImpl's (policy/policy_net.h,
// pointer head with or without the free map, the grid head or the mixture head), evaluated in
// float in a different summation order, so logits
// agree with forward to float rounding (tested within 1e-4, same argmax:
// tests/policy/policy_kernel_test.cc), not bit for bit.
#pragma once

#include <array>
#include <vector>

#include "policy/policy_net.h"

namespace lcagent::policy {

// An immutable copy of a policy's weights with a batch-1 forward. Thread-safe (const).
class PolicyKernel {
 public:
  // Copies the weights of `net` (any mode; the policy has no dropout or batch statistics).
  explicit PolicyKernel(const PolicyNetImpl& net);

  // Per-thread working memory, reused across calls.
  struct Scratch {
    std::vector<float> x, h, qkv, mixed, mlp, tmp, in;
  };

  // logits [grid * grid] for goal [goal_dim] and the state vector (layout in policy_net.h).
  // `logits` is resized.
  void Logits(const float* goal, const std::array<float, kPolicyStateSize>& state, std::vector<float>& logits,
              Scratch& scratch) const;

  const PolicyConfig& config() const { return config_; }

  struct Linear {
    int in = 0, out = 0;
    std::vector<float> weight;  // [in, out] row-major: the transpose of torch's [out, in]
    std::vector<float> bias;    // [out] (empty: none)
  };
  struct LayerNorm {
    std::vector<float> weight, bias;
  };
  struct Block {
    LayerNorm ln_1, ln_2;
    Linear qkv, out, fc1, fc2;
  };

 private:
  // The mixture head's logits from the final goal token t0 [W].
  void MixtureLogits(const float* t0, std::vector<float>& logits, Scratch& s) const;

  PolicyConfig config_;
  Linear mixture_proj_;
  Linear goal_proj_, effector_proj_, object_proj_, query_proj_, pointer_query_, pointer_key_, pointer_prior_;
  std::vector<float> type_embedding_;  // [5, W]
  std::vector<Block> blocks_;
  LayerNorm ln_final_;
  std::vector<float> freqs_;         // pi f_b [B]
  std::vector<float> cell_centres_;  // [K*K, 2]
  std::vector<float> cell_keys_;     // cell_proj(cell_features) [K*K, W] (free map or grid head only)
  std::vector<float> cell_bias_;     // [K*K] (free map or grid head only)
  float inv_two_var_ = 0.0f;         // 1 / (2 sigma^2)
  float uniform_logit_ = 0.0f;
};

}  // namespace lcagent::policy

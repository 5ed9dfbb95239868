// Speed figures of the policy (what `lcagent bench policy` prints): the actors' batch-1 action
// (PolicyKernel through PolicyActor::Act), the torch forward at batch 1 for comparison, and BC
// training throughput. Timing lives here so the CLI stays torch-free; tests never assert times.
#pragma once

#include <cstdint>

#include "policy/policy_config.h"

namespace lcagent::policy {

// What to measure.
struct PolicyBenchConfig {
  PolicyConfig policy;       // architecture (default: the agent's)
  BcConfig bc;               // BC settings (batch_size, shards) for the training figure
  double seconds = 2.0;      // wall time per measurement (at least one call each)
  uint64_t seed = 0;         // random weights and states
};

// Measured figures.
struct PolicyBenchResult {
  double act_us = 0;               // PolicyActor::Act (kernel), wall microseconds per call
  double act_cpu_us = 0;           // the same, thread CPU microseconds per call
  double torch_forward_us = 0;     // PolicyActor::Logits at batch 1 (libtorch), wall microseconds per call
  double bc_samples_per_s = 0;     // BcTrainer::Step (forward + backward + Adam) at bc.batch_size
  int64_t parameters = 0;          // policy parameter count
};

// Runs the measurements on random states and goals (the calling thread's torch thread count).
PolicyBenchResult RunPolicyBench(const PolicyBenchConfig& config);

}  // namespace lcagent::policy

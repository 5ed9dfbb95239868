// Behavioural cloning of the policy: cross-entropy on the grid cell of the taken action, Adam.
//
// Checkpoints. One safetensors file (nn/tensor_file.h) holds
//   <param name>                  every PolicyNet parameter and buffer (policy_net.h names)
//   adam/<param name>/exp_avg     Adam's first moment      (trainer checkpoints, after >= 1 step)
//   adam/<param name>/exp_avg_sq  Adam's second moment
//   adam/<param name>/step        Adam's step count, int64 0-d
// and metadata {"format": "lcagent-policy" | "lcagent-bc", "format_version": "1",
// "config": PolicyConfigToJson, "steps": trainer steps}. Loading checks the format, the config
// against the model, and every tensor's name, shape and dtype (nn/state_dict_loader.h), and
// names the file and the tensor in its error. A trainer restored with Load continues exactly as
// if it had never stopped (same losses bit for bit at the same thread count and batches).
// Step's throughput: `lcagent bench train` (README).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <torch/optim/adam.h>
#include <torch/types.h>

#include "policy/policy_net.h"

namespace lcagent::policy {

// A policy and its optimiser; one Step per batch.
class BcTrainer {
 public:
  // Trains `net` in place (the holder is shared: the caller's handle sees the updates).
  BcTrainer(PolicyNet net, BcConfig config);

  // One Adam step of cross-entropy on the cell of the taken action; goals [B, G], states [B, 15],
  // cells int64 [B] in [0, K*K); returns the loss; throws lcagent::Error if the loss is not finite
  // (the weights are left unchanged) or on bad shapes or cells.
  double Step(const torch::Tensor& goals, const torch::Tensor& states, const torch::Tensor& cells);

  // Top-1 accuracy on a batch (eval mode, no grad; restores the mode). Not concurrent with Step.
  double Accuracy(const torch::Tensor& goals, const torch::Tensor& states, const torch::Tensor& cells) const;

  // The trained policy (train it only through Step; do not assign a new net to it).
  PolicyNet& net();
  // Steps taken (restored by Load).
  int64_t steps() const;
  // The hyper-parameters.
  const BcConfig& config() const;

  // Writes weights, Adam state and the step counter to one safetensors file (format above).
  void Save(const std::string& path) const;
  // Restores what Save wrote into this trainer (same PolicyConfig); throws lcagent::Error naming the
  // file and the tensor on a mismatch, a missing tensor or a truncated file. Nothing changes on error.
  void Load(const std::string& path);

 private:
  PolicyNet net_;
  BcConfig config_;
  std::vector<PolicyNet> replicas_;  // shards 1.. compute on these (weights copied in each Step)
  torch::optim::Adam optimizer_;
  int64_t steps_ = 0;
};

// Saves only the weights + config (for the actors or the evaluation), format "lcagent-policy".
void SavePolicy(const std::string& path, PolicyNet& net);
// Loads what SavePolicy (or BcTrainer::Save: the Adam tensors are ignored) wrote; the config
// comes from the file's metadata. Throws lcagent::Error naming the file and the culprit.
PolicyNet LoadPolicy(const std::string& path);

// Share of rows whose argmax cell lies within `tolerance` cells (Chebyshev, on the grid x grid
// layout) of `cells`; tolerance 0 is top-1 accuracy. logits [B, grid*grid], cells int64 [B].
double CellAccuracy(const torch::Tensor& logits, const torch::Tensor& cells, int grid, int tolerance = 0);

}  // namespace lcagent::policy

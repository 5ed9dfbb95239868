// Optimiser and random-generator state as named tensors, so a training checkpoint (weights +
// Adam + RNG + counters) is one safetensors file (nn/tensor_file.h) and never a pickle.
//
// Adam's per-parameter state is stored under the parameter's module name:
//   <prefix><name>/step            int64 0-d   steps taken (drives the bias correction)
//   <prefix><name>/exp_avg         like the parameter, first moment
//   <prefix><name>/exp_avg_sq      like the parameter, second moment
//   <prefix><name>/max_exp_avg_sq  like the parameter (only with amsgrad)
// Parameters Adam has not stepped yet have no entries. A CPU generator's state is the uint8
// tensor of at::Generator::get_state() (mt19937 state and the cached normal draw).
#pragma once

#include <string>
#include <utility>
#include <vector>

#include <torch/nn/module.h>
#include <torch/optim/adam.h>

#include "nn/tensor_file.h"

namespace lcagent {

// Named tensors in save order (what SaveTensorFile takes).
using NamedTensors = std::vector<std::pair<std::string, torch::Tensor>>;

// Appends Adam's state for the module's parameters (by module name) to `out`, as copies.
void AppendAdamState(const torch::optim::Adam& optimizer, const torch::nn::Module& module, const std::string& prefix,
                     NamedTensors& out);

// Restores Adam's state for the module's parameters from `tensors` (entries under `prefix`),
// replacing any state it had; parameters without entries are left without state. Throws
// lcagent::Error naming `source` and the tensor for an entry of no parameter, a wrong shape or
// dtype, or an incomplete entry.
void RestoreAdamState(torch::optim::Adam& optimizer, const torch::nn::Module& module, const TensorMap& tensors,
                      const std::string& prefix, const std::string& source);

// The state of a CPU generator (a copy).
torch::Tensor GeneratorState(const torch::Generator& generator);

// Sets a CPU generator's state; throws lcagent::Error naming `source` if `state` is not one.
void RestoreGeneratorState(torch::Generator& generator, const torch::Tensor& state, const std::string& source);

// The tensors of `tensors` whose names start with `prefix`, with the prefix removed.
TensorMap WithPrefix(const TensorMap& tensors, const std::string& prefix);

}  // namespace lcagent

// Safetensors files as torch tensors: load a file into name -> tensor, save tensors to a file.
#pragma once

#include <map>
#include <string>
#include <utility>
#include <vector>

#include <torch/types.h>

#include "io/safetensors.h"

namespace lcagent {

// Tensors by name (sorted, so iteration order is deterministic).
using TensorMap = std::map<std::string, torch::Tensor>;

// The torch scalar type of a safetensors dtype (kBool -> torch::kBool, kBF16 -> torch::kBFloat16, ...).
torch::ScalarType ToTorchDtype(TensorDtype dtype);

// The safetensors dtype of a torch scalar type; throws lcagent::Error for types safetensors lacks.
TensorDtype FromTorchDtype(torch::ScalarType type, const std::string& context);

// Loads every tensor of a safetensors file as an owned, contiguous CPU tensor; `metadata`, if
// given, receives the "__metadata__" entries. Throws lcagent::Error naming the file and tensor.
TensorMap LoadTensorFile(const std::string& path, std::map<std::string, std::string>* metadata = nullptr);

// Converts a parsed file into tensors (copies the bytes).
TensorMap TensorsFromSafetensors(const SafetensorsFile& file);

// Saves tensors (moved to CPU and made contiguous) in the given order, with metadata.
void SaveTensorFile(const std::string& path, const std::vector<std::pair<std::string, torch::Tensor>>& tensors,
                    const std::map<std::string, std::string>& metadata = {});

}  // namespace lcagent

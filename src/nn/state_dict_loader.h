// Checked loading of a safetensors state dict into a torch::nn::Module (and saving one).
//
// Every module parameter and buffer is looked up under a file name (the module name mapped by
// `map_name`); shape and dtype must match exactly; every value must be finite (no NaN, no
// infinity); every file tensor must be consumed and every parameter found. Errors name the source, the file tensor and the module parameter, and say how
// to fix it (wrong config, wrong file). Aliases cover checkpoints that store one tensor for
// several parameters (T5's tied embeddings: "encoder.embed_tokens.weight" -> "shared.weight").
#pragma once

#include <functional>
#include <map>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include <torch/nn/module.h>

#include "nn/tensor_file.h"

namespace lcagent {

// Maps a module parameter/buffer name (e.g. "visual.conv1.weight") to its file tensor name.
using TensorNameMap = std::function<std::string(const std::string& module_name)>;

// How LoadStateDict matches a file to a module.
struct StateDictLoadOptions {
  TensorNameMap map_name;                      // module name -> file name; identity when empty
  std::map<std::string, std::string> aliases;  // file name absent from the file -> file tensor that stands in
  std::set<std::string> allow_unused;          // file tensors the module may leave unconsumed
  bool convert_float = false;                  // cast floating file tensors (e.g. F16) to the parameter's float dtype
};

// What LoadStateDict did.
struct StateDictLoadReport {
  int loaded = 0;                    // parameters and buffers written
  std::vector<std::string> aliased;  // module names that were filled through an alias
  std::vector<std::string> unused;   // allow-listed file tensors left unconsumed
};

// Copies `tensors` into `module`'s parameters and buffers (no grad); throws lcagent::Error naming
// `source` and the culprit on any missing, unused, mis-shaped, mis-typed or non-finite tensor. Nothing is
// written unless every check passes.
StateDictLoadReport LoadStateDict(torch::nn::Module& module, const TensorMap& tensors, const std::string& source,
                                  const StateDictLoadOptions& options = {});

// LoadTensorFile(path) followed by LoadStateDict.
StateDictLoadReport LoadStateDictFile(torch::nn::Module& module, const std::string& path,
                                      const StateDictLoadOptions& options = {});

// The module's parameters then buffers under their file names, in registration order.
std::vector<std::pair<std::string, torch::Tensor>> NamedStateTensors(const torch::nn::Module& module,
                                                                     const TensorNameMap& map_name = {});

// Saves NamedStateTensors(module, map_name) to a safetensors file with metadata.
void SaveStateDict(const torch::nn::Module& module, const std::string& path,
                   const std::map<std::string, std::string>& metadata = {}, const TensorNameMap& map_name = {});

}  // namespace lcagent

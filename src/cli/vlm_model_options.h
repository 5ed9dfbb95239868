// Command-line flags that choose the VLM to train (shared by vlm-train and vlm-study); the model
// is built by vlm::BuildModel (vlm/model_spec.h).
#pragma once

#include <CLI/CLI.hpp>

#include "vlm/model_spec.h"

namespace lcagent::cli {

// Registers --init, --init-config, --tokenizer-file and --vision-width, --vision-layers,
// --vision-heads, --patch-size on `sub`, bound to the fields of `spec`.
void AddVlmModelFlags(CLI::App& sub, vlm::ModelSpec& spec);

}  // namespace lcagent::cli

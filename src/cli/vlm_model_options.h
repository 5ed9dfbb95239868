// Command-line options that choose the VLM to train (shared by vlm-train and vlm-study): the
// default from-scratch model with a word tokenizer, or OpenAI CLIP weights (--init).
#pragma once

#include <memory>
#include <string>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "vlm/clip_model.h"
#include "vlm/tokenizer.h"
#include "vlm/vlm_dataset.h"

namespace lcagent::cli {

// A model to train and its tokenizer.
struct VlmModelChoice {
  vlm::ClipModel model{nullptr};
  std::shared_ptr<const vlm::Tokenizer> tokenizer;
};

// Raw option values; Build() turns them into a model.
struct VlmModelOptions {
  std::string init, init_config, tokenizer_file;
  // The from-scratch image tower's size (ClipConfig's defaults unless given); with --init the
  // architecture is --init-config's, so these are refused there.
  int vision_width = vlm::ClipConfig{}.vision_width;
  int vision_layers = vlm::ClipConfig{}.vision_layers;
  int vision_heads = vlm::ClipConfig{}.vision_heads;
  int patch_size = vlm::ClipConfig{}.vision_patch_size;

  // Registers --init, --init-config, --tokenizer-file and --vision-width, --vision-layers,
  // --vision-heads, --patch-size on `sub`.
  void Add(CLI::App& sub);
  // The options as JSON (for a command's config.json and its resume check).
  nlohmann::json ToJson() const;
  // A model for `data`'s views and captions with threshold `gamma`: ClipConfig{} and a word
  // tokenizer over the captions, or with --init the CLIP architecture of --init-config and the
  // BPE tokenizer, loading the OpenAI weights when `load_weights` (skip it when a checkpoint will
  // replace them). Weights are drawn from torch's global generator: seed it first. Throws
  // lcagent::Error when --init lacks --init-config or --tokenizer-file, files are unreadable, an
  // image-tower size is given with --init, or the size is inconsistent (ClipConfig::Validate names
  // the field: heads must divide the width, the patch the view side).
  VlmModelChoice Build(const vlm::VlmDataset& data, double gamma, bool load_weights = true) const;
};

}  // namespace lcagent::cli

// Which VLM to train and how to build it: the default from-scratch model with a word tokenizer
// over the data's captions, or OpenAI CLIP's architecture and weights (init). Shared by
// `lcagent vlm-train` and the data-size study (vlm_study.h).
#pragma once

#include <memory>
#include <string>

#include <nlohmann/json.hpp>

#include "vlm/clip_model.h"
#include "vlm/tokenizer.h"
#include "vlm/vlm_dataset.h"

namespace lcagent::vlm {

// The model choice as plain settings (the CLI's --init ... --patch-size flags bind to these).
struct ModelSpec {
  std::string init;            // OpenAI CLIP weights (.safetensors, OpenAI names); empty: from scratch
  std::string init_config;     // config.json with the CLIP constructor arguments (with init)
  std::string tokenizer_file;  // bpe_simple_vocab_16e6.txt.gz (with init)
  // The from-scratch image tower's size (ClipConfig's defaults unless set); with init the
  // architecture is init_config's, so these must stay at their defaults there.
  int vision_width = ClipConfig{}.vision_width;
  int vision_layers = ClipConfig{}.vision_layers;
  int vision_heads = ClipConfig{}.vision_heads;
  int patch_size = ClipConfig{}.vision_patch_size;

  // The settings as JSON (for a command's config.json and its resume check).
  nlohmann::json ToJson() const;
};

// A model to train and its tokenizer.
struct BuiltModel {
  ClipModel model{nullptr};
  std::shared_ptr<const Tokenizer> tokenizer;
  int initialised_tensors = 0;  // tensors loaded from spec.init (0: none loaded)
};

// A model for `data`'s views and captions with threshold `gamma`: ClipConfig{} with the spec's
// image-tower size and a word tokenizer over the captions, or with init the CLIP architecture of
// init_config and the BPE tokenizer, loading the OpenAI weights when `load_weights` (skip it when
// a checkpoint will replace them). Weights are drawn from torch's global generator: seed it
// first. Throws lcagent::Error when init lacks init_config or tokenizer_file, files are
// unreadable, an image-tower size is set with init, or the size is inconsistent
// (ClipConfig::Validate names the field: heads must divide the width, the patch the view side).
BuiltModel BuildModel(const ModelSpec& spec, const VlmDataset& data, double gamma, bool load_weights = true);

}  // namespace lcagent::vlm

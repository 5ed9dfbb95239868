// The VLM's architecture and inference settings (ClipConfig), free of libtorch so that the CLI,
// benchmarks' settings and configs can name them without compiling torch's headers. The model
// itself is clip_model.h.
#pragma once

#include <string>
#include <vector>

#include <nlohmann/json_fwd.hpp>

namespace lcagent::vlm {

// Architecture and inference settings; JSON keys follow OpenAI's CLIP constructor arguments.
struct ClipConfig {
  // OpenAI constructor arguments.
  int embed_dim = 128;          // joint embedding size
  int image_resolution = 128;   // side of one (square) view
  int vision_layers = 3;        // residual blocks of the ViT
  int vision_width = 64;        // ViT model width
  int vision_patch_size = 16;   // conv1 kernel and stride
  int context_length = 16;      // text tokens per caption
  int vocab_size = 14;          // token embedding rows (from the tokenizer)
  int transformer_width = 64;   // text model width
  int transformer_heads = 2;    // text heads (taken from the config, never derived)
  int transformer_layers = 2;   // text residual blocks
  // Ours.
  int vision_heads = 2;                 // ViT heads (OpenAI's rule vision_width/64 when a config omits it)
  int num_views = 2;                    // camera views per observation (1 for OpenAI weights)
  std::string pooling = "eot";          // "eot" (first eot_id) or "argmax" (largest id, OpenAI)
  long eot_id = 2;                      // end-of-text id for "eot" pooling
  double gamma = 0.8;                   // detection threshold on the cosine
  std::string tokenizer = "word";       // tokenizer kind: "word" or "clip_bpe"
  std::string tokenizer_file = "vocab.txt";  // vocabulary file name inside the model directory
  std::vector<double> image_mean = {0.48145466, 0.4578275, 0.40821073};   // per channel, on [0,1] pixels
  std::vector<double> image_std = {0.26862954, 0.26130258, 0.27577711};   // per channel

  // Patch grid side G = image_resolution / vision_patch_size.
  int Grid() const { return image_resolution / vision_patch_size; }
  // Throws lcagent::Error naming the first inconsistent field (divisibility, heads, pooling, ...).
  void Validate() const;
};

// Reads a config: OpenAI-style {"constructor_args": {...}} plus optional lcagent keys (top level
// or under "lcagent"; the fixture's "derived.vision_heads" is honoured). Validates it.
ClipConfig ClipConfigFromJson(const nlohmann::json& j, const std::string& source);

// The JSON form that ClipConfigFromJson reads back.
nlohmann::json ClipConfigToJson(const ClipConfig& c);

}  // namespace lcagent::vlm

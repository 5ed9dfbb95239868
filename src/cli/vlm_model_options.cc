#include "cli/vlm_model_options.h"

namespace lcagent::cli {

void AddVlmModelFlags(CLI::App& sub, vlm::ModelSpec& spec) {
  sub.add_option("--init", spec.init, "Start from OpenAI CLIP weights (.safetensors, OpenAI names)");
  sub.add_option("--init-config", spec.init_config, "config.json with the CLIP constructor arguments (with --init)");
  sub.add_option("--tokenizer-file", spec.tokenizer_file, "bpe_simple_vocab_16e6.txt.gz (with --init)");
  sub.add_option("--vision-width", spec.vision_width, "From-scratch ViT: model width")->capture_default_str()->check(CLI::PositiveNumber);
  sub.add_option("--vision-layers", spec.vision_layers, "From-scratch ViT: residual blocks")->capture_default_str()->check(CLI::PositiveNumber);
  sub.add_option("--vision-heads", spec.vision_heads, "From-scratch ViT: attention heads (divide the width)")
      ->capture_default_str()->check(CLI::PositiveNumber);
  sub.add_option("--patch-size", spec.patch_size, "From-scratch ViT: patch side in pixels (divides the view side)")
      ->capture_default_str()->check(CLI::PositiveNumber);
}

}  // namespace lcagent::cli

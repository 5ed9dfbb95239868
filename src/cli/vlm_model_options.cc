#include "cli/vlm_model_options.h"

#include <cstdio>
#include <fstream>

#include <nlohmann/json.hpp>

#include "core/error.h"
#include "vlm/clip_init.h"
#include "vlm/clip_tokenizer.h"
#include "vlm/word_tokenizer.h"

namespace lcagent::cli {

void VlmModelOptions::Add(CLI::App& sub) {
  sub.add_option("--init", init, "Start from OpenAI CLIP weights (.safetensors, OpenAI names)");
  sub.add_option("--init-config", init_config, "config.json with the CLIP constructor arguments (with --init)");
  sub.add_option("--tokenizer-file", tokenizer_file, "bpe_simple_vocab_16e6.txt.gz (with --init)");
  sub.add_option("--vision-width", vision_width, "From-scratch ViT: model width")->capture_default_str()->check(CLI::PositiveNumber);
  sub.add_option("--vision-layers", vision_layers, "From-scratch ViT: residual blocks")->capture_default_str()->check(CLI::PositiveNumber);
  sub.add_option("--vision-heads", vision_heads, "From-scratch ViT: attention heads (divide the width)")
      ->capture_default_str()->check(CLI::PositiveNumber);
  sub.add_option("--patch-size", patch_size, "From-scratch ViT: patch side in pixels (divides the view side)")
      ->capture_default_str()->check(CLI::PositiveNumber);
}

nlohmann::json VlmModelOptions::ToJson() const {
  return {{"init", init}, {"init_config", init_config}, {"tokenizer_file", tokenizer_file},
          {"vision_width", vision_width}, {"vision_layers", vision_layers}, {"vision_heads", vision_heads},
          {"patch_size", patch_size}};
}

VlmModelChoice VlmModelOptions::Build(const vlm::VlmDataset& data, double gamma, bool load_weights) const {
  VlmModelChoice out;
  if (init.empty()) {
    auto word = std::make_shared<vlm::WordTokenizer>(vlm::WordTokenizer::FromTexts(data.captions));
    vlm::ClipConfig c;
    c.num_views = static_cast<int>(data.images.size(1));
    c.image_resolution = static_cast<int>(data.images.size(2));
    c.vocab_size = static_cast<int>(word->VocabSize());
    c.eot_id = word->EotId();
    c.gamma = gamma;
    c.vision_width = vision_width;
    c.vision_layers = vision_layers;
    c.vision_heads = vision_heads;
    c.vision_patch_size = patch_size;
    try {
      c.Validate();
    } catch (const Error& e) {
      throw Error(std::string(e.what()) + " (set by --vision-width, --vision-layers, --vision-heads, --patch-size)");
    }
    out.model = vlm::ClipModel(c);
    out.tokenizer = word;
    return out;
  }
  const vlm::ClipConfig defaults;
  if (vision_width != defaults.vision_width || vision_layers != defaults.vision_layers ||
      vision_heads != defaults.vision_heads || patch_size != defaults.vision_patch_size) {
    throw Error("--vision-width, --vision-layers, --vision-heads and --patch-size size a from-scratch model; with --init "
                "the architecture is --init-config's (drop them)");
  }
  if (init_config.empty() || tokenizer_file.empty()) {
    throw Error("--init needs --init-config (the CLIP config.json) and --tokenizer-file (bpe_simple_vocab_16e6.txt.gz)");
  }
  std::ifstream in(init_config);
  if (!in) throw Error("cannot open --init-config '" + init_config + "'");
  vlm::ClipConfig c = vlm::ClipConfigFromJson(nlohmann::json::parse(in), init_config);
  c.num_views = static_cast<int>(data.images.size(1));
  c.image_resolution = static_cast<int>(data.images.size(2));
  c.gamma = gamma;
  out.tokenizer = std::make_shared<vlm::ClipTokenizer>(vlm::ClipTokenizer::Load(tokenizer_file));
  out.model = vlm::ClipModel(c);
  if (load_weights) {
    const StateDictLoadReport r = vlm::InitFromClipWeights(out.model, init);
    std::fprintf(stderr, "initialised %d tensors from %s\n", r.loaded, init.c_str());
  }
  return out;
}

}  // namespace lcagent::cli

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
    out.model = vlm::ClipModel(c);
    out.tokenizer = word;
    return out;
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

#include "vlm/model_spec.h"

#include <fstream>

#include "core/error.h"
#include "vlm/clip_init.h"
#include "vlm/clip_tokenizer.h"
#include "vlm/word_tokenizer.h"

namespace lcagent::vlm {

nlohmann::json ModelSpec::ToJson() const {
  return {{"init", init}, {"init_config", init_config}, {"tokenizer_file", tokenizer_file},
          {"vision_width", vision_width}, {"vision_layers", vision_layers}, {"vision_heads", vision_heads},
          {"patch_size", patch_size}};
}

BuiltModel BuildModel(const ModelSpec& spec, const VlmDataset& data, double gamma, bool load_weights) {
  BuiltModel out;
  if (spec.init.empty()) {
    auto word = std::make_shared<WordTokenizer>(WordTokenizer::FromTexts(data.captions));
    ClipConfig c;
    c.num_views = static_cast<int>(data.images.size(1));
    c.image_resolution = static_cast<int>(data.images.size(2));
    c.vocab_size = static_cast<int>(word->VocabSize());
    c.eot_id = word->EotId();
    c.gamma = gamma;
    c.vision_width = spec.vision_width;
    c.vision_layers = spec.vision_layers;
    c.vision_heads = spec.vision_heads;
    c.vision_patch_size = spec.patch_size;
    try {
      c.Validate();
    } catch (const Error& e) {
      throw Error(std::string(e.what()) + " (set by --vision-width, --vision-layers, --vision-heads, --patch-size)");
    }
    out.model = ClipModel(c);
    out.tokenizer = word;
    return out;
  }
  const ClipConfig defaults;
  if (spec.vision_width != defaults.vision_width || spec.vision_layers != defaults.vision_layers ||
      spec.vision_heads != defaults.vision_heads || spec.patch_size != defaults.vision_patch_size) {
    throw Error("--vision-width, --vision-layers, --vision-heads and --patch-size size a from-scratch model; with --init "
                "the architecture is --init-config's (drop them)");
  }
  if (spec.init_config.empty() || spec.tokenizer_file.empty()) {
    throw Error("--init needs --init-config (the CLIP config.json) and --tokenizer-file (bpe_simple_vocab_16e6.txt.gz)");
  }
  std::ifstream in(spec.init_config);
  if (!in) throw Error("cannot open --init-config '" + spec.init_config + "'");
  ClipConfig c = ClipConfigFromJson(nlohmann::json::parse(in), spec.init_config);
  c.num_views = static_cast<int>(data.images.size(1));
  c.image_resolution = static_cast<int>(data.images.size(2));
  c.gamma = gamma;
  out.tokenizer = std::make_shared<ClipTokenizer>(ClipTokenizer::Load(spec.tokenizer_file));
  out.model = ClipModel(c);
  if (load_weights) out.initialised_tensors = InitFromClipWeights(out.model, spec.init).loaded;
  return out;
}

}  // namespace lcagent::vlm

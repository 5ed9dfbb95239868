#include "vlm/clip_config.h"

#include <cstdint>
#include <limits>
#include <string>
#include <type_traits>

#include <nlohmann/json.hpp>

#include "core/error.h"

namespace lcagent::vlm {
namespace {

template <typename T>
void Read(const nlohmann::json& j, const char* key, T& out, const std::string& source) {
  if (!j.contains(key)) return;
  const nlohmann::json& v = j.at(key);
  auto wrong = [&](const std::string& kind) {
    throw Error("VLM config " + source + ": key '" + key + "' must be " + kind + ", got " + v.dump());
  };
  if constexpr (std::is_same_v<T, int>) {
    // Checked here, not by nlohmann's get<int>: a float there is converted with a cast that is
    // undefined behaviour out of int's range (1e30), and a large integer would be cut silently.
    if (!v.is_number_integer()) wrong("an integer");
    const bool fits = v.is_number_unsigned()
                          ? v.get<std::uint64_t>() <= static_cast<std::uint64_t>(std::numeric_limits<int>::max())
                          : v.get<std::int64_t>() >= std::numeric_limits<int>::min() &&
                                v.get<std::int64_t>() <= std::numeric_limits<int>::max();
    if (!fits) wrong("an integer in int's range");
    out = static_cast<int>(v.get<std::int64_t>());
  } else {
    try {
      out = v.get<T>();
    } catch (const nlohmann::json::exception& e) {
      throw Error("VLM config " + source + ": key '" + key + "' has the wrong type: " + e.what());
    }
  }
}

}  // namespace

void ClipConfig::Validate() const {
  auto fail = [](const std::string& what) { throw Error("VLM config: " + what); };
  auto positive = [&](int v, const char* name) {
    if (v <= 0) fail(std::string(name) + " must be positive, got " + std::to_string(v));
  };
  positive(embed_dim, "embed_dim");
  positive(image_resolution, "image_resolution");
  positive(vision_layers, "vision_layers");
  positive(vision_width, "vision_width");
  positive(vision_patch_size, "vision_patch_size");
  positive(context_length, "context_length");
  positive(vocab_size, "vocab_size");
  positive(transformer_width, "transformer_width");
  positive(transformer_heads, "transformer_heads");
  positive(transformer_layers, "transformer_layers");
  positive(vision_heads, "vision_heads");
  positive(num_views, "num_views");
  if (image_resolution % vision_patch_size != 0) {
    fail("image_resolution " + std::to_string(image_resolution) + " is not a multiple of vision_patch_size " +
         std::to_string(vision_patch_size));
  }
  if (vision_width % vision_heads != 0) {
    fail("vision_width " + std::to_string(vision_width) + " is not divisible by vision_heads " + std::to_string(vision_heads));
  }
  if (transformer_width % transformer_heads != 0) {
    fail("transformer_width " + std::to_string(transformer_width) + " is not divisible by transformer_heads " +
         std::to_string(transformer_heads));
  }
  if (pooling != "eot" && pooling != "argmax") fail("pooling must be \"eot\" or \"argmax\", got \"" + pooling + "\"");
  if (pooling == "eot" && (eot_id < 0 || eot_id >= vocab_size)) {
    fail("eot_id " + std::to_string(eot_id) + " is outside the vocabulary of " + std::to_string(vocab_size));
  }
  if (!(gamma > -1.0 && gamma < 1.0)) fail("gamma must lie in (-1, 1) (a cosine threshold), got " + std::to_string(gamma));
  if (image_mean.size() != 3 || image_std.size() != 3) fail("image_mean and image_std need 3 values (RGB)");
  for (double s : image_std)
    if (!(s > 0)) fail("image_std values must be positive");
}

ClipConfig ClipConfigFromJson(const nlohmann::json& j, const std::string& source) {
  if (!j.is_object() || !j.contains("constructor_args") || !j["constructor_args"].is_object()) {
    throw Error("VLM config " + source + ": missing object \"constructor_args\" (OpenAI CLIP constructor arguments)");
  }
  ClipConfig c;
  const nlohmann::json& a = j["constructor_args"];
  const char* required[] = {"embed_dim",       "image_resolution", "vision_layers",     "vision_width",
                            "vision_patch_size", "context_length",  "vocab_size",        "transformer_width",
                            "transformer_heads", "transformer_layers"};
  for (const char* k : required)
    if (!a.contains(k)) throw Error("VLM config " + source + ": constructor_args lacks \"" + k + "\"");
  Read(a, "embed_dim", c.embed_dim, source);
  Read(a, "image_resolution", c.image_resolution, source);
  Read(a, "vision_layers", c.vision_layers, source);
  Read(a, "vision_width", c.vision_width, source);
  Read(a, "vision_patch_size", c.vision_patch_size, source);
  Read(a, "context_length", c.context_length, source);
  Read(a, "vocab_size", c.vocab_size, source);
  Read(a, "transformer_width", c.transformer_width, source);
  Read(a, "transformer_heads", c.transformer_heads, source);
  Read(a, "transformer_layers", c.transformer_layers, source);
  // OpenAI configs: the ViT's own rule, one head per 64 channels; single view; argmax pooling.
  c.vision_heads = std::max(1, c.vision_width / 64);
  c.num_views = 1;
  c.pooling = "argmax";
  c.tokenizer = "clip_bpe";
  c.tokenizer_file = "bpe_simple_vocab_16e6.txt.gz";
  if (j.contains("derived") && j["derived"].is_object()) Read(j["derived"], "vision_heads", c.vision_heads, source);
  const nlohmann::json& ours = j.contains("lcagent") ? j["lcagent"] : j;
  Read(ours, "vision_heads", c.vision_heads, source);
  Read(ours, "num_views", c.num_views, source);
  Read(ours, "pooling", c.pooling, source);
  Read(ours, "eot_id", c.eot_id, source);
  Read(ours, "gamma", c.gamma, source);
  Read(ours, "tokenizer", c.tokenizer, source);
  Read(ours, "tokenizer_file", c.tokenizer_file, source);
  Read(ours, "image_mean", c.image_mean, source);
  Read(ours, "image_std", c.image_std, source);
  try {
    c.Validate();
  } catch (const Error& e) {
    throw Error(std::string(e.what()) + " (in " + source + ")");
  }
  return c;
}

nlohmann::json ClipConfigToJson(const ClipConfig& c) {
  nlohmann::json j;
  j["constructor_args"] = {{"embed_dim", c.embed_dim},
                           {"image_resolution", c.image_resolution},
                           {"vision_layers", c.vision_layers},
                           {"vision_width", c.vision_width},
                           {"vision_patch_size", c.vision_patch_size},
                           {"context_length", c.context_length},
                           {"vocab_size", c.vocab_size},
                           {"transformer_width", c.transformer_width},
                           {"transformer_heads", c.transformer_heads},
                           {"transformer_layers", c.transformer_layers}};
  j["lcagent"] = {{"format", "lcagent-vlm"},
                  {"format_version", 1},
                  {"vision_heads", c.vision_heads},
                  {"num_views", c.num_views},
                  {"pooling", c.pooling},
                  {"eot_id", c.eot_id},
                  {"gamma", c.gamma},
                  {"tokenizer", c.tokenizer},
                  {"tokenizer_file", c.tokenizer_file},
                  {"image_mean", c.image_mean},
                  {"image_std", c.image_std}};
  return j;
}

}  // namespace lcagent::vlm

#include "planner/t5_model.h"

#include <cmath>
#include <fstream>
#include <limits>

#include <nlohmann/json.hpp>

#include "core/error.h"
#include "nn/state_dict_loader.h"

namespace lcagent {
namespace {

constexpr float kMaskValue = std::numeric_limits<float>::lowest();

torch::nn::Linear NoBias(int64_t in, int64_t out) {
  return torch::nn::Linear(torch::nn::LinearOptions(in, out).bias(false));
}

torch::Tensor Activate(const torch::Tensor& x, const std::string& act) {
  if (act == "gelu_new") {
    // The tanh GELU of Hugging Face's NewGELUActivation.
    const double k = std::sqrt(2.0 / M_PI);
    return 0.5 * x * (1.0 + torch::tanh(k * (x + 0.044715 * torch::pow(x, 3.0))));
  }
  if (act == "gelu") return torch::gelu(x);
  return torch::relu(x);
}

// Hugging Face's T5Attention._relative_position_bucket on relative = key - query positions.
torch::Tensor RelativeBucket(torch::Tensor rel, bool bidirectional, int64_t num_buckets, int64_t max_distance) {
  torch::Tensor buckets = torch::zeros_like(rel);
  if (bidirectional) {
    num_buckets /= 2;
    buckets = buckets + (rel > 0).to(torch::kLong) * num_buckets;
    rel = torch::abs(rel);
  } else {
    rel = -torch::min(rel, torch::zeros_like(rel));
  }
  const int64_t max_exact = num_buckets / 2;
  const torch::Tensor is_small = rel < max_exact;
  torch::Tensor large =
      max_exact + (torch::log(rel.to(torch::kFloat) / static_cast<float>(max_exact)) /
                   std::log(static_cast<double>(max_distance) / max_exact) * (num_buckets - max_exact))
                      .to(torch::kLong);
  large = torch::min(large, torch::full_like(large, num_buckets - 1));
  return buckets + torch::where(is_small, rel, large);
}

// Padding mask [B, S] -> additive bias [B, 1, 1, S].
torch::Tensor PaddingBias(const torch::Tensor& mask) {
  return ((1.0 - mask.to(torch::kFloat)) * kMaskValue).unsqueeze(1).unsqueeze(1);
}

int64_t Int(const nlohmann::json& j, const char* key, int64_t def, const std::string& path, bool required) {
  if (!j.contains(key) || j[key].is_null()) {
    if (required) throw Error("T5 config '" + path + "': missing key '" + key + "'");
    return def;
  }
  if (!j[key].is_number_integer()) throw Error("T5 config '" + path + "': '" + key + "' must be an integer");
  return j[key].get<int64_t>();
}

// ReadT5Config's reading of the parsed file.
T5Config T5ConfigFromJson(const nlohmann::json& j, const std::string& path);

}  // namespace

T5Config ReadT5Config(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw Error("T5 config '" + path + "' cannot be read");
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception& e) {
    throw Error("T5 config '" + path + "': not valid JSON (" + e.what() + ")");
  }
  // The value() and get() reads below throw nlohmann's type_error for a key of another type (a
  // string for layer_norm_epsilon, a number for feed_forward_proj): reported as this file's error.
  try {
    return T5ConfigFromJson(j, path);
  } catch (const nlohmann::json::exception& e) {
    throw Error("T5 config '" + path + "': a key holds a value of the wrong type (" + e.what() + ")");
  }
}

namespace {

T5Config T5ConfigFromJson(const nlohmann::json& j, const std::string& path) {
  T5Config c;
  c.vocab_size = Int(j, "vocab_size", 0, path, true);
  c.d_model = Int(j, "d_model", 0, path, true);
  c.d_kv = Int(j, "d_kv", 0, path, true);
  c.d_ff = Int(j, "d_ff", 0, path, true);
  c.num_layers = Int(j, "num_layers", 0, path, true);
  c.num_decoder_layers = Int(j, "num_decoder_layers", c.num_layers, path, false);
  c.num_heads = Int(j, "num_heads", 0, path, true);
  c.relative_attention_num_buckets = Int(j, "relative_attention_num_buckets", 32, path, false);
  c.relative_attention_max_distance = Int(j, "relative_attention_max_distance", 128, path, false);
  c.pad_token_id = Int(j, "pad_token_id", 0, path, false);
  c.eos_token_id = Int(j, "eos_token_id", 1, path, false);
  c.decoder_start_token_id = Int(j, "decoder_start_token_id", c.pad_token_id, path, false);
  if (j.contains("layer_norm_epsilon")) c.layer_norm_epsilon = j["layer_norm_epsilon"].get<double>();
  c.tie_word_embeddings = j.value("tie_word_embeddings", true);  // HF's default when absent
  const std::string ff = j.value("feed_forward_proj", std::string("relu"));
  if (ff == "gated-gelu") {
    c.gated = true;
    c.activation = "gelu_new";
  } else if (ff == "relu" || ff == "gated-relu") {
    c.gated = ff == "gated-relu";
    c.activation = "relu";
  } else if (ff == "gelu" || ff == "gated-gelu_new") {
    c.gated = ff != "gelu";
    c.activation = ff == "gelu" ? "gelu" : "gelu_new";
  } else {
    throw Error("T5 config '" + path + "': feed_forward_proj '" + ff +
                "' is not supported (gated-gelu, relu, gated-relu, gelu)");
  }
  if (j.contains("dense_act_fn") && j["dense_act_fn"].is_string()) {
    const std::string act = j["dense_act_fn"].get<std::string>();
    if (act != "gelu_new" && act != "gelu" && act != "relu") {
      throw Error("T5 config '" + path + "': dense_act_fn '" + act + "' is not supported (gelu_new, gelu, relu)");
    }
    c.activation = act;
  }
  if (c.d_model <= 0 || c.d_kv <= 0 || c.num_heads <= 0 || c.d_ff <= 0 || c.vocab_size <= 0 ||
      c.num_layers <= 0 || c.num_decoder_layers <= 0) {
    throw Error("T5 config '" + path + "': sizes must be positive");
  }
  return c;
}

}  // namespace

double T5EncodeFlops(const T5Config& c, int64_t s) {
  const double inner = static_cast<double>(c.num_heads * c.d_kv), d = c.d_model;
  const double ff = (c.gated ? 3.0 : 2.0) * d * c.d_ff;
  const double per_layer = s * (4.0 * d * inner + ff) + 2.0 * s * s * inner;
  return 2.0 * c.num_layers * per_layer;
}

double T5DecodeStepFlops(const T5Config& c, int64_t src_len, int64_t pos) {
  const double inner = static_cast<double>(c.num_heads * c.d_kv), d = c.d_model;
  const double ff = (c.gated ? 3.0 : 2.0) * d * c.d_ff;
  // Self q,k,v,o + cross q,o (cross k,v are cached) + attention over pos+1 and src_len keys + ff.
  const double per_layer = 4.0 * d * inner + 2.0 * d * inner + 2.0 * (pos + 1) * inner + 2.0 * src_len * inner + ff;
  return 2.0 * (c.num_decoder_layers * per_layer + d * c.vocab_size);
}

int64_t T5ParameterCount(const T5Config& c) {
  const int64_t inner = c.num_heads * c.d_kv, d = c.d_model;
  const int64_t attn = 4 * d * inner, ff = (c.gated ? 3 : 2) * d * c.d_ff;
  const int64_t bias = c.relative_attention_num_buckets * c.num_heads;
  const int64_t enc = c.num_layers * (attn + ff + 2 * d) + bias + d;
  const int64_t dec = c.num_decoder_layers * (2 * attn + ff + 3 * d) + bias + d;
  return c.vocab_size * d * (c.tie_word_embeddings ? 1 : 2) + enc + dec;
}

T5LayerNormImpl::T5LayerNormImpl(int64_t d, double e) : eps(e) {
  weight = register_parameter("weight", torch::ones({d}));
}

torch::Tensor T5LayerNormImpl::forward(const torch::Tensor& x) {
  const torch::Tensor var = x.to(torch::kFloat).pow(2).mean(-1, /*keepdim=*/true);
  return weight * (x * torch::rsqrt(var + eps));
}

T5AttentionImpl::T5AttentionImpl(const T5Config& c, bool has_relative_bias, bool bidir)
    : heads(c.num_heads),
      d_kv(c.d_kv),
      num_buckets(c.relative_attention_num_buckets),
      max_distance(c.relative_attention_max_distance),
      bidirectional(bidir) {
  const int64_t inner = c.num_heads * c.d_kv;
  q = register_module("q", NoBias(c.d_model, inner));
  k = register_module("k", NoBias(c.d_model, inner));
  v = register_module("v", NoBias(c.d_model, inner));
  o = register_module("o", NoBias(inner, c.d_model));
  if (has_relative_bias) {
    relative_attention_bias =
        register_module("relative_attention_bias", torch::nn::Embedding(c.relative_attention_num_buckets, c.num_heads));
  }
}

torch::Tensor T5AttentionImpl::Heads(torch::nn::Linear& proj, const torch::Tensor& x) {
  return proj->forward(x).view({x.size(0), x.size(1), heads, d_kv}).transpose(1, 2);
}

torch::Tensor T5AttentionImpl::Attend(const torch::Tensor& qh, const torch::Tensor& kh, const torch::Tensor& vh,
                                      const torch::Tensor& bias) {
  torch::Tensor scores = torch::matmul(qh, kh.transpose(3, 2)) + bias;
  const torch::Tensor w = torch::softmax(scores.to(torch::kFloat), -1).to(scores.scalar_type());
  const torch::Tensor out = torch::matmul(w, vh).transpose(1, 2).contiguous();
  return o->forward(out.view({out.size(0), out.size(1), heads * d_kv}));
}

torch::Tensor T5AttentionImpl::PositionBias(int64_t q_len, int64_t k_len, int64_t q_offset) {
  if (!relative_attention_bias) throw Error("T5: PositionBias called on a layer without a bias table");
  const auto opts = torch::TensorOptions().dtype(torch::kLong);
  const torch::Tensor ctx = torch::arange(q_offset, q_offset + q_len, opts).unsqueeze(1);
  const torch::Tensor mem = torch::arange(k_len, opts).unsqueeze(0);
  const torch::Tensor buckets = RelativeBucket(mem - ctx, bidirectional, num_buckets, max_distance);
  return relative_attention_bias->forward(buckets).permute({2, 0, 1}).unsqueeze(0);  // [1, H, q, k]
}

T5DenseImpl::T5DenseImpl(const T5Config& c) : activation(c.activation) {
  if (c.gated) {
    wi_0 = register_module("wi_0", NoBias(c.d_model, c.d_ff));
    wi_1 = register_module("wi_1", NoBias(c.d_model, c.d_ff));
  } else {
    wi = register_module("wi", NoBias(c.d_model, c.d_ff));
  }
  wo = register_module("wo", NoBias(c.d_ff, c.d_model));
}

torch::Tensor T5DenseImpl::forward(const torch::Tensor& x) {
  if (wi_0) return wo->forward(Activate(wi_0->forward(x), activation) * wi_1->forward(x));
  return wo->forward(Activate(wi->forward(x), activation));
}

T5SubLayerImpl::T5SubLayerImpl(const T5Config& c, const std::string& kind, bool has_relative_bias, bool bidir) {
  if (kind == "DenseReluDense") {
    dense = register_module(kind, T5Dense(c));
  } else {
    attention = register_module(kind, T5Attention(c, has_relative_bias, bidir));
  }
  layer_norm = register_module("layer_norm", T5LayerNorm(c.d_model, c.layer_norm_epsilon));
}

T5BlockImpl::T5BlockImpl(const T5Config& c, bool decoder, bool has_relative_bias) {
  self_attn = T5SubLayer(c, "SelfAttention", has_relative_bias, !decoder);
  layer->push_back(self_attn);
  if (decoder) {
    cross_attn = T5SubLayer(c, "EncDecAttention", false, false);
    layer->push_back(cross_attn);
  }
  ff = T5SubLayer(c, "DenseReluDense", false, false);
  layer->push_back(ff);
  register_module("layer", layer);
}

T5StackImpl::T5StackImpl(const T5Config& c, bool decoder) {
  const int64_t n = decoder ? c.num_decoder_layers : c.num_layers;
  for (int64_t i = 0; i < n; ++i) {
    blocks.emplace_back(c, decoder, /*has_relative_bias=*/i == 0);
    block->push_back(blocks.back());
  }
  register_module("block", block);
  final_layer_norm = register_module("final_layer_norm", T5LayerNorm(c.d_model, c.layer_norm_epsilon));
}

T5ModelImpl::T5ModelImpl(const T5Config& c) : config(c) {
  shared = register_module("shared", torch::nn::Embedding(c.vocab_size, c.d_model));
  encoder = register_module("encoder", T5Stack(c, false));
  decoder = register_module("decoder", T5Stack(c, true));
  if (!c.tie_word_embeddings) lm_head = register_module("lm_head", NoBias(c.d_model, c.vocab_size));
}

torch::Tensor T5ModelImpl::Encode(const torch::Tensor& input_ids, const torch::Tensor& attention_mask) {
  torch::Tensor x = shared->forward(input_ids);
  const int64_t s = input_ids.size(1);
  const torch::Tensor bias =
      encoder->blocks[0]->self_attn->attention->PositionBias(s, s, 0) + PaddingBias(attention_mask);
  for (T5Block& b : encoder->blocks) {
    T5Attention& a = b->self_attn->attention;
    const torch::Tensor h = b->self_attn->layer_norm->forward(x);
    x = x + a->Attend(a->Heads(a->q, h), a->Heads(a->k, h), a->Heads(a->v, h), bias);
    x = x + b->ff->dense->forward(b->ff->layer_norm->forward(x));
  }
  return encoder->final_layer_norm->forward(x);
}

torch::Tensor T5ModelImpl::Logits(const torch::Tensor& decoder_states) {
  torch::Tensor h = decoder->final_layer_norm->forward(decoder_states);
  if (lm_head) return lm_head->forward(h);
  h = h * std::pow(static_cast<double>(config.d_model), -0.5);
  return torch::matmul(h, shared->weight.t());
}

torch::Tensor T5ModelImpl::DecodeLogits(const torch::Tensor& decoder_input_ids, const torch::Tensor& encoder_states,
                                        const torch::Tensor& attention_mask) {
  torch::Tensor x = shared->forward(decoder_input_ids);
  const int64_t t = decoder_input_ids.size(1);
  const torch::Tensor causal =
      torch::triu(torch::full({t, t}, kMaskValue), /*diagonal=*/1).unsqueeze(0).unsqueeze(0);
  const torch::Tensor self_bias = decoder->blocks[0]->self_attn->attention->PositionBias(t, t, 0) + causal;
  const torch::Tensor cross_bias = PaddingBias(attention_mask);
  for (T5Block& b : decoder->blocks) {
    T5Attention& a = b->self_attn->attention;
    torch::Tensor h = b->self_attn->layer_norm->forward(x);
    x = x + a->Attend(a->Heads(a->q, h), a->Heads(a->k, h), a->Heads(a->v, h), self_bias);
    T5Attention& c = b->cross_attn->attention;
    h = b->cross_attn->layer_norm->forward(x);
    x = x + c->Attend(c->Heads(c->q, h), c->Heads(c->k, encoder_states), c->Heads(c->v, encoder_states), cross_bias);
    x = x + b->ff->dense->forward(b->ff->layer_norm->forward(x));
  }
  return Logits(x);
}

T5GreedyOutput T5ModelImpl::GreedyDecode(const torch::Tensor& input_ids, const torch::Tensor& attention_mask,
                                         int64_t max_new_tokens, bool keep_step_logits, bool stop_at_eos) {
  return GreedyDecodeFrom(Encode(input_ids, attention_mask), attention_mask, max_new_tokens, keep_step_logits,
                          stop_at_eos);
}

T5GreedyOutput T5ModelImpl::GreedyDecodeFrom(const torch::Tensor& enc, const torch::Tensor& attention_mask,
                                             int64_t max_new_tokens, bool keep_step_logits, bool stop_at_eos) {
  const int64_t batch = enc.size(0);
  const torch::Tensor cross_bias = PaddingBias(attention_mask);
  std::vector<T5LayerCache> cache(decoder->blocks.size());
  for (size_t i = 0; i < cache.size(); ++i) {
    T5Attention& c = decoder->blocks[i]->cross_attn->attention;
    cache[i].cross_k = c->Heads(c->k, enc);
    cache[i].cross_v = c->Heads(c->v, enc);
  }
  std::vector<torch::Tensor> ids = {torch::full({batch, 1}, config.decoder_start_token_id, torch::kLong)};
  std::vector<torch::Tensor> step_logits;
  torch::Tensor finished = torch::zeros({batch}, torch::kBool);
  T5Attention& bias_layer = decoder->blocks[0]->self_attn->attention;
  for (int64_t pos = 0; pos < max_new_tokens; ++pos) {
    torch::Tensor x = shared->forward(ids.back());  // [B, 1, D]
    // The query is the newest position; keys are positions 0..pos (all visible: no causal mask).
    const torch::Tensor self_bias = bias_layer->PositionBias(1, pos + 1, pos);
    for (size_t i = 0; i < cache.size(); ++i) {
      T5Block& b = decoder->blocks[i];
      T5Attention& a = b->self_attn->attention;
      torch::Tensor h = b->self_attn->layer_norm->forward(x);
      const torch::Tensor kn = a->Heads(a->k, h), vn = a->Heads(a->v, h);
      cache[i].self_k = pos == 0 ? kn : torch::cat({cache[i].self_k, kn}, 2);
      cache[i].self_v = pos == 0 ? vn : torch::cat({cache[i].self_v, vn}, 2);
      x = x + a->Attend(a->Heads(a->q, h), cache[i].self_k, cache[i].self_v, self_bias);
      T5Attention& c = b->cross_attn->attention;
      h = b->cross_attn->layer_norm->forward(x);
      x = x + c->Attend(c->Heads(c->q, h), cache[i].cross_k, cache[i].cross_v, cross_bias);
      x = x + b->ff->dense->forward(b->ff->layer_norm->forward(x));
    }
    const torch::Tensor logits = Logits(x).select(1, 0);  // [B, V]
    if (keep_step_logits) step_logits.push_back(logits.unsqueeze(1));
    torch::Tensor next = logits.argmax(-1);
    next = torch::where(finished, torch::full_like(next, config.pad_token_id), next);
    ids.push_back(next.unsqueeze(1));
    finished = finished | (next == config.eos_token_id);
    if (stop_at_eos && finished.all().item<bool>()) break;
  }
  T5GreedyOutput out;
  out.ids = torch::cat(ids, 1);
  if (keep_step_logits && !step_logits.empty()) out.step_logits = torch::cat(step_logits, 1);
  return out;
}

void LoadT5Weights(T5Model& model, const std::string& safetensors_path) {
  StateDictLoadOptions opts;
  // Hugging Face's save_pretrained drops these copies of shared.weight; older files keep them.
  opts.allow_unused = {"encoder.embed_tokens.weight", "decoder.embed_tokens.weight"};
  if (model->config.tie_word_embeddings) opts.allow_unused.insert("lm_head.weight");
  opts.convert_float = true;
  LoadStateDictFile(*model, safetensors_path, opts);
}

}  // namespace lcagent

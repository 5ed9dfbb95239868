// Native T5 v1.1 / FLAN-T5 runtime in libtorch: encoder-decoder with RMS layer norm, relative
// position buckets (computed in block 0 of each stack and shared), gated-GELU (or ReLU) feed
// forward, untied LM head, and greedy decoding with a KV cache. Parameter names are the Hugging
// Face state-dict names ("encoder.block.0.layer.0.SelfAttention.q.weight"), so a
// model.safetensors from the Hub loads as is. Checked against ../shared/fixtures/t5.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <torch/torch.h>

namespace lcagent {

// Architecture hyper-parameters, read from a Hugging Face config.json (same key names).
// Defaults are flan-t5-base.
struct T5Config {
  int64_t vocab_size = 32128;        // embedding rows (SentencePiece pieces + extra ids + padding)
  int64_t d_model = 768;             // residual width
  int64_t d_kv = 64;                 // per-head width (heads x d_kv need not equal d_model)
  int64_t d_ff = 2048;               // feed-forward width
  int64_t num_layers = 12;           // encoder blocks
  int64_t num_decoder_layers = 12;   // decoder blocks
  int64_t num_heads = 12;            // attention heads
  int64_t relative_attention_num_buckets = 32;   // position buckets (half per direction in the encoder)
  int64_t relative_attention_max_distance = 128; // distance where the log-spaced buckets end
  double layer_norm_epsilon = 1e-6;  // RMS norm epsilon
  bool gated = true;                 // feed_forward_proj "gated-gelu" (v1.1) vs "relu" (v1.0)
  std::string activation = "gelu_new";  // "gelu_new" (tanh GELU), "gelu", or "relu"
  bool tie_word_embeddings = false;  // v1.0 ties lm_head to shared and rescales by d_model^-0.5
  int64_t pad_token_id = 0;          // padding id (also what finished rows emit)
  int64_t eos_token_id = 1;          // end of sequence
  int64_t decoder_start_token_id = 0;  // first decoder input
};

// Reads config.json; throws lcagent::Error naming the file and the key on a missing or bad value.
T5Config ReadT5Config(const std::string& path);

// Multiply-adds x2 for one greedy decoding step at decoder position `pos` with `src_len` encoder
// tokens (self- and cross-attention projections, attention products, feed forward, LM head).
double T5DecodeStepFlops(const T5Config& c, int64_t src_len, int64_t pos);
// FLOPs of encoding `src_len` tokens.
double T5EncodeFlops(const T5Config& c, int64_t src_len);
// Number of parameters of the architecture.
int64_t T5ParameterCount(const T5Config& c);

// RMS norm without mean or bias: w * x * rsqrt(mean(x^2) + eps).
struct T5LayerNormImpl : torch::nn::Module {
  // A norm over the last dimension of size d.
  T5LayerNormImpl(int64_t d, double eps);
  // Normalises x [..., d].
  torch::Tensor forward(const torch::Tensor& x);
  torch::Tensor weight;  // "weight" [d]
  double eps;            // epsilon inside the rsqrt
};
TORCH_MODULE(T5LayerNorm);

// Multi-head attention without the 1/sqrt(d) scale; optional relative position bias table.
struct T5AttentionImpl : torch::nn::Module {
  // q/k/v/o projections; the bias table only in block 0 of a stack.
  T5AttentionImpl(const T5Config& c, bool has_relative_bias, bool bidirectional);
  // [B, L, D] -> [B, H, L, d_kv] through one of q/k/v.
  torch::Tensor Heads(torch::nn::Linear& proj, const torch::Tensor& x);
  // softmax(q k^T + bias) v, merged and projected by o: q [B,H,Lq,dkv], k/v [B,H,Lk,dkv].
  torch::Tensor Attend(const torch::Tensor& q, const torch::Tensor& k, const torch::Tensor& v,
                       const torch::Tensor& bias);
  // Relative position bias [1, H, q_len, k_len] for queries at positions q_offset.. q_offset+q_len-1.
  torch::Tensor PositionBias(int64_t q_len, int64_t k_len, int64_t q_offset);
  torch::nn::Linear q{nullptr}, k{nullptr}, v{nullptr}, o{nullptr};  // [inner, d_model] / [d_model, inner]
  torch::nn::Embedding relative_attention_bias{nullptr};              // [buckets, heads] or null
  int64_t heads, d_kv, num_buckets, max_distance;                     // from the config
  bool bidirectional;                                                 // encoder buckets vs causal ones
};
TORCH_MODULE(T5Attention);

// Feed forward: wo(act(wi_0 x) * wi_1 x) when gated, wo(act(wi x)) otherwise.
struct T5DenseImpl : torch::nn::Module {
  // Gated (wi_0, wi_1, wo) or plain (wi, wo) by config.gated.
  explicit T5DenseImpl(const T5Config& c);
  // x [..., d_model] -> [..., d_model].
  torch::Tensor forward(const torch::Tensor& x);
  torch::nn::Linear wi{nullptr}, wi_0{nullptr}, wi_1{nullptr}, wo{nullptr};  // unused ones stay null
  std::string activation;  // config.activation
};
TORCH_MODULE(T5Dense);

// One sub-layer: a pre-norm and an attention or feed-forward body (HF names: layer.N.*).
struct T5SubLayerImpl : torch::nn::Module {
  // kind: "SelfAttention", "EncDecAttention" or "DenseReluDense" (the HF child name).
  T5SubLayerImpl(const T5Config& c, const std::string& kind, bool has_relative_bias, bool bidirectional);
  T5LayerNorm layer_norm{nullptr};  // pre-norm
  T5Attention attention{nullptr};  // "SelfAttention" or "EncDecAttention"
  T5Dense dense{nullptr};          // "DenseReluDense"
};
TORCH_MODULE(T5SubLayer);

// One block: self-attention, cross-attention (decoder only), feed forward.
struct T5BlockImpl : torch::nn::Module {
  // Encoder blocks have layer.0 (self) and layer.1 (ff); decoder blocks add cross-attention as layer.1.
  T5BlockImpl(const T5Config& c, bool decoder, bool has_relative_bias);
  torch::nn::ModuleList layer;                                       // registered: "layer.N.*" names
  T5SubLayer self_attn{nullptr}, cross_attn{nullptr}, ff{nullptr};  // typed views of `layer`
};
TORCH_MODULE(T5Block);

// A stack of blocks with a final norm ("encoder" or "decoder").
struct T5StackImpl : torch::nn::Module {
  // num_layers (encoder) or num_decoder_layers (decoder) blocks.
  T5StackImpl(const T5Config& c, bool decoder);
  torch::nn::ModuleList block;            // registered: "block.N.*" names
  std::vector<T5Block> blocks;            // typed views of `block`
  T5LayerNorm final_layer_norm{nullptr};  // after the last block
};
TORCH_MODULE(T5Stack);

// Key/value cache of one decoder block during greedy decoding.
struct T5LayerCache {
  torch::Tensor self_k, self_v;    // [B, H, t, d_kv], grows by one position per step
  torch::Tensor cross_k, cross_v;  // [B, H, S, d_kv], computed once from the encoder states
};

// Result of GreedyDecode.
struct T5GreedyOutput {
  torch::Tensor ids;          // [B, 1 + steps] int64, starting with decoder_start_token_id
  torch::Tensor step_logits;  // [B, steps, V] last-position logits of each step (if requested)
};

// The whole model (HF T5ForConditionalGeneration). All forwards are pure; call eval() and use
// NoGradGuard for inference.
struct T5ModelImpl : torch::nn::Module {
  // Randomly initialised; load weights with LoadT5Weights.
  explicit T5ModelImpl(const T5Config& c);

  // Encoder states [B, S, D] after the final norm; mask [B, S] (1 = token, 0 = padding).
  torch::Tensor Encode(const torch::Tensor& input_ids, const torch::Tensor& attention_mask);
  // Teacher-forced decoder logits [B, T, V] (causal self-attention, no cache).
  torch::Tensor DecodeLogits(const torch::Tensor& decoder_input_ids, const torch::Tensor& encoder_states,
                             const torch::Tensor& attention_mask);
  // Greedy decoding with a KV cache for at most `max_new_tokens` steps; stops when every row has
  // produced EOS (later positions of a finished row are pad_token_id) unless `stop_at_eos` is false
  // (benchmarks decode a fixed number of steps).
  T5GreedyOutput GreedyDecode(const torch::Tensor& input_ids, const torch::Tensor& attention_mask,
                              int64_t max_new_tokens, bool keep_step_logits = false, bool stop_at_eos = true);
  // The decoding half of GreedyDecode, from encoder states already computed by Encode.
  T5GreedyOutput GreedyDecodeFrom(const torch::Tensor& encoder_states, const torch::Tensor& attention_mask,
                                  int64_t max_new_tokens, bool keep_step_logits = false, bool stop_at_eos = true);

  // Final norm + LM head (with the v1.0 rescale when tied).
  torch::Tensor Logits(const torch::Tensor& decoder_states);

  T5Config config;                              // the architecture
  torch::nn::Embedding shared{nullptr};         // "shared.weight", the token embedding of both stacks
  T5Stack encoder{nullptr}, decoder{nullptr};   // "encoder.*", "decoder.*"
  torch::nn::Linear lm_head{nullptr};  // null when tie_word_embeddings
};
TORCH_MODULE(T5Model);

// Loads model.safetensors into `model`, checking every tensor's name, shape and dtype (floating
// checkpoints in F16/BF16 are converted). encoder/decoder.embed_tokens.weight, when present, are
// copies of shared.weight and are accepted unused. Throws lcagent::Error naming the culprit.
void LoadT5Weights(T5Model& model, const std::string& safetensors_path);

}  // namespace lcagent

// The VLM's dual encoder: OpenAI CLIP's architecture (clip/model.py, ViT variant) in libtorch.
//
// Module names map 1:1 onto OpenAI CLIP state-dict names ("visual.conv1.weight",
// "transformer.resblocks.0.attn.in_proj_weight", "logit_scale", ...), so OpenAI checkpoints
// converted to safetensors load with the identity name map and every tensor checked.
//
// Image path (VisionTransformer "visual"):
//   conv1 (patch P, stride P, no bias) -> patch tokens -> prepend class_embedding
//   -> + positional_embedding -> ln_pre -> pre-LN residual blocks -> ln_post(token 0) -> @ proj
// Text path: token_embedding + positional_embedding -> causal pre-LN blocks -> ln_final
//   -> row at the end token -> @ text_projection.
// Block: x += out_proj(MHA(ln_1(x))); x += c_proj(QuickGELU(c_fc(ln_2(x)))), QuickGELU = x*sigmoid(1.702x).
//
// Two camera views. Each view (square, image_resolution) is cut into G x G patches by the same
// conv1; the patch tokens of all views are concatenated after the class token, in view order:
//   token 0: class, tokens 1 .. G*G: view 0, tokens G*G+1 .. 2*G*G: view 1.
// visual.positional_embedding has 1 + num_views*G*G rows, so every patch of every view has its
// own learned position (this subsumes a separate per-view embedding). Because P divides the view
// size, this is exactly the ViT of the two views placed side by side (one H x 2W image) with
// the tokens in a different order. With num_views = 1 the module is OpenAI's ViT unchanged,
// which is the path OpenAI weights and the fixture use.
//
// Pooling of the text tower: "argmax" takes the position of the largest id (OpenAI: the EOT id
// 49407 is the largest); "eot" takes the first position equal to eot_id (the word tokenizer,
// whose EOT id is 2).
#pragma once

#include <string>
#include <vector>

#include <torch/nn/module.h>
#include <torch/nn/modules/container/modulelist.h>
#include <torch/nn/modules/conv.h>
#include <torch/nn/modules/embedding.h>
#include <torch/nn/modules/linear.h>
#include <torch/nn/modules/normalization.h>

#include "vlm/clip_config.h"

namespace lcagent::vlm {

// Multi-head self-attention with OpenAI's parameter names (in_proj_weight/bias stacking q, k, v).
struct AttentionImpl : torch::nn::Module {
  AttentionImpl(int width, int heads);
  // x [B, L, W]; mask [L, L] additive (-inf above the diagonal) or undefined.
  torch::Tensor forward(const torch::Tensor& x, const torch::Tensor& mask);
  int heads;
  torch::Tensor in_proj_weight, in_proj_bias;
  torch::nn::Linear out_proj{nullptr};
};
TORCH_MODULE(Attention);

// The MLP of a block: c_fc -> QuickGELU -> c_proj.
struct MlpImpl : torch::nn::Module {
  explicit MlpImpl(int width);
  // x [..., W].
  torch::Tensor forward(const torch::Tensor& x);
  torch::nn::Linear c_fc{nullptr}, c_proj{nullptr};
};
TORCH_MODULE(Mlp);

// A pre-LN residual block: attn, ln_1, mlp, ln_2.
struct ResidualBlockImpl : torch::nn::Module {
  ResidualBlockImpl(int width, int heads);
  // x [B, L, W].
  torch::Tensor forward(const torch::Tensor& x, const torch::Tensor& mask);
  Attention attn{nullptr};
  torch::nn::LayerNorm ln_1{nullptr}, ln_2{nullptr};
  Mlp mlp{nullptr};
};
TORCH_MODULE(ResidualBlock);

// A stack of residual blocks ("resblocks.{i}").
struct TransformerImpl : torch::nn::Module {
  TransformerImpl(int width, int layers, int heads);
  // x [B, L, W].
  torch::Tensor forward(torch::Tensor x, const torch::Tensor& mask);
  torch::nn::ModuleList resblocks{nullptr};
};
TORCH_MODULE(Transformer);

// The ViT image encoder over num_views views (see the file comment for the token layout).
struct VisionTransformerImpl : torch::nn::Module {
  explicit VisionTransformerImpl(const ClipConfig& c);
  // images [B, V, 3, S, S] (or [B, 3, S, S] when V = 1), normalised -> [B, embed_dim], not normalised.
  torch::Tensor forward(const torch::Tensor& images);
  int num_views;
  int resolution;  // side of one view
  torch::nn::Conv2d conv1{nullptr};
  torch::Tensor class_embedding, positional_embedding, proj;
  torch::nn::LayerNorm ln_pre{nullptr}, ln_post{nullptr};
  Transformer transformer{nullptr};
};
TORCH_MODULE(VisionTransformer);

// CLIP: image tower "visual", text tower at the top level, learned logit_scale (log of the scale).
struct ClipModelImpl : torch::nn::Module {
  explicit ClipModelImpl(const ClipConfig& c);
  // CLIP.encode_image: [B, (V,) 3, S, S] -> [B, embed_dim], not normalised.
  torch::Tensor EncodeImage(const torch::Tensor& images);
  // CLIP.encode_text: int64 ids [T, context_length] -> [T, embed_dim], not normalised.
  torch::Tensor EncodeText(const torch::Tensor& tokens);
  // CLIP.forward's logits_per_image: exp(logit_scale) * normalize(img) @ normalize(txt)^T, [B, T].
  torch::Tensor forward(const torch::Tensor& images, const torch::Tensor& tokens);

  ClipConfig config;
  VisionTransformer visual{nullptr};
  Transformer transformer{nullptr};
  torch::nn::Embedding token_embedding{nullptr};
  torch::Tensor positional_embedding, text_projection, logit_scale;
  torch::nn::LayerNorm ln_final{nullptr};
};
TORCH_MODULE(ClipModel);

// Converts rendered views to the encoder's input: uint8 [B, V, H, W, 3] (RGB, HWC as rendered)
// -> float [B, V, 3, H, W], scaled to [0,1] and normalised with the config's mean and std.
// Throws lcagent::Error on a wrong dtype, rank, view count or size.
torch::Tensor PreprocessImages(const torch::Tensor& rgb, const ClipConfig& c);

}  // namespace lcagent::vlm

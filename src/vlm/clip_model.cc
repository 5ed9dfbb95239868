#include "vlm/clip_model.h"

#include <cmath>


#include "core/error.h"

namespace lcagent::vlm {
namespace {

torch::Tensor QuickGelu(const torch::Tensor& x) { return x * torch::sigmoid(1.702 * x); }

torch::nn::LayerNorm MakeLayerNorm(int width) {
  return torch::nn::LayerNorm(torch::nn::LayerNormOptions({width}).eps(1e-5));
}

// Additive causal mask: -inf strictly above the diagonal, as OpenAI's build_attention_mask.
torch::Tensor CausalMask(int64_t n, const torch::TensorOptions& opts) {
  return torch::full({n, n}, -std::numeric_limits<float>::infinity(), opts).triu(1);
}

// OpenAI's initialize_parameters for the blocks of one tower.
void InitTransformer(TransformerImpl& t, int width, int layers) {
  torch::NoGradGuard no_grad;
  const double proj_std = std::pow(width, -0.5) * std::pow(2.0 * layers, -0.5);
  const double attn_std = std::pow(width, -0.5);
  const double fc_std = std::pow(2.0 * width, -0.5);
  for (const auto& m : *t.resblocks) {
    auto* b = m->as<ResidualBlockImpl>();
    b->attn->in_proj_weight.normal_(0, attn_std);
    b->attn->out_proj->weight.normal_(0, proj_std);
    b->mlp->c_fc->weight.normal_(0, fc_std);
    b->mlp->c_proj->weight.normal_(0, proj_std);
  }
}

}  // namespace

AttentionImpl::AttentionImpl(int width, int heads_) : heads(heads_) {
  in_proj_weight = register_parameter("in_proj_weight", torch::empty({3 * width, width}));
  in_proj_bias = register_parameter("in_proj_bias", torch::zeros({3 * width}));
  out_proj = register_module("out_proj", torch::nn::Linear(width, width));
  torch::NoGradGuard no_grad;
  torch::nn::init::xavier_uniform_(in_proj_weight);
  out_proj->bias.zero_();
}

torch::Tensor AttentionImpl::forward(const torch::Tensor& x, const torch::Tensor& mask) {
  const int64_t b = x.size(0), l = x.size(1), w = x.size(2), d = w / heads;
  const std::vector<torch::Tensor> qkv = torch::nn::functional::linear(x, in_proj_weight, in_proj_bias).chunk(3, -1);
  auto split = [&](const torch::Tensor& t) { return t.reshape({b, l, heads, d}).transpose(1, 2); };
  const torch::Tensor q = split(qkv[0]) * (1.0 / std::sqrt(static_cast<double>(d)));
  torch::Tensor scores = torch::matmul(q, split(qkv[1]).transpose(-2, -1));
  if (mask.defined()) scores = scores + mask;
  const torch::Tensor out = torch::matmul(torch::softmax(scores, -1), split(qkv[2]));
  return out_proj(out.transpose(1, 2).reshape({b, l, w}));
}

MlpImpl::MlpImpl(int width) {
  c_fc = register_module("c_fc", torch::nn::Linear(width, 4 * width));
  c_proj = register_module("c_proj", torch::nn::Linear(4 * width, width));
}

torch::Tensor MlpImpl::forward(const torch::Tensor& x) { return c_proj(QuickGelu(c_fc(x))); }

ResidualBlockImpl::ResidualBlockImpl(int width, int heads) {
  attn = register_module("attn", Attention(width, heads));
  ln_1 = register_module("ln_1", MakeLayerNorm(width));
  mlp = register_module("mlp", Mlp(width));
  ln_2 = register_module("ln_2", MakeLayerNorm(width));
}

torch::Tensor ResidualBlockImpl::forward(const torch::Tensor& x, const torch::Tensor& mask) {
  torch::Tensor h = x + attn(ln_1(x), mask);
  return h + mlp(ln_2(h));
}

TransformerImpl::TransformerImpl(int width, int layers, int heads) {
  resblocks = register_module("resblocks", torch::nn::ModuleList());
  for (int i = 0; i < layers; ++i) resblocks->push_back(ResidualBlock(width, heads));
}

torch::Tensor TransformerImpl::forward(torch::Tensor x, const torch::Tensor& mask) {
  for (const auto& m : *resblocks) x = m->as<ResidualBlockImpl>()->forward(x, mask);
  return x;
}

VisionTransformerImpl::VisionTransformerImpl(const ClipConfig& c)
    : num_views(c.num_views), resolution(c.image_resolution) {
  const int w = c.vision_width, g = c.Grid();
  conv1 = register_module("conv1", torch::nn::Conv2d(torch::nn::Conv2dOptions(3, w, c.vision_patch_size)
                                                         .stride(c.vision_patch_size)
                                                         .bias(false)));
  const double scale = std::pow(w, -0.5);
  class_embedding = register_parameter("class_embedding", scale * torch::randn({w}));
  positional_embedding =
      register_parameter("positional_embedding", scale * torch::randn({1 + c.num_views * g * g, w}));
  ln_pre = register_module("ln_pre", MakeLayerNorm(w));
  transformer = register_module("transformer", Transformer(w, c.vision_layers, c.vision_heads));
  ln_post = register_module("ln_post", MakeLayerNorm(w));
  proj = register_parameter("proj", scale * torch::randn({w, c.embed_dim}));
  InitTransformer(*transformer, w, c.vision_layers);
}

torch::Tensor VisionTransformerImpl::forward(const torch::Tensor& images) {
  torch::Tensor x = images;
  if (x.dim() == 4 && num_views == 1) x = x.unsqueeze(1);
  const int64_t side = resolution;
  if (x.dim() != 5 || x.size(1) != num_views || x.size(2) != 3 || x.size(3) != side || x.size(4) != side) {
    throw Error("VLM image encoder: expected images [B, " + std::to_string(num_views) + ", 3, " + std::to_string(side) +
                ", " + std::to_string(side) + "], got " + c10::str(x.sizes()));
  }
  const int64_t b = x.size(0), w = class_embedding.size(0);
  x = conv1(x.reshape({b * num_views, 3, side, side}));    // [B*V, W, G, G]
  x = x.flatten(2).transpose(1, 2).reshape({b, -1, w});    // [B, V*G*G, W], view-major
  x = torch::cat({class_embedding.expand({b, 1, w}), x}, 1);  // class token first
  x = ln_pre(x + positional_embedding);
  x = transformer(x, torch::Tensor());
  return torch::matmul(ln_post(x.select(1, 0)), proj);
}

ClipModelImpl::ClipModelImpl(const ClipConfig& c) : config(c) {
  c.Validate();
  visual = register_module("visual", VisionTransformer(c));
  transformer = register_module("transformer", Transformer(c.transformer_width, c.transformer_layers, c.transformer_heads));
  token_embedding = register_module("token_embedding", torch::nn::Embedding(c.vocab_size, c.transformer_width));
  positional_embedding = register_parameter("positional_embedding", torch::empty({c.context_length, c.transformer_width}));
  ln_final = register_module("ln_final", MakeLayerNorm(c.transformer_width));
  text_projection = register_parameter("text_projection", torch::empty({c.transformer_width, c.embed_dim}));
  logit_scale = register_parameter("logit_scale", torch::full({}, std::log(1 / 0.07)));
  torch::NoGradGuard no_grad;
  token_embedding->weight.normal_(0, 0.02);
  positional_embedding.normal_(0, 0.01);
  text_projection.normal_(0, std::pow(c.transformer_width, -0.5));
  InitTransformer(*transformer, c.transformer_width, c.transformer_layers);
}

torch::Tensor ClipModelImpl::EncodeImage(const torch::Tensor& images) { return visual(images); }

torch::Tensor ClipModelImpl::EncodeText(const torch::Tensor& tokens) {
  if (tokens.dim() != 2 || tokens.size(1) != config.context_length || tokens.scalar_type() != torch::kInt64) {
    throw Error("VLM text encoder: expected int64 tokens [T, " + std::to_string(config.context_length) + "], got " +
                std::string(c10::toString(tokens.scalar_type())) + " " + c10::str(tokens.sizes()));
  }
  const int64_t l = tokens.size(1);
  torch::Tensor x = token_embedding(tokens) + positional_embedding;
  x = ln_final(transformer(x, CausalMask(l, x.options())));
  const torch::Tensor pos = config.pooling == "argmax" ? tokens.argmax(-1) : (tokens == config.eot_id).to(torch::kInt32).argmax(-1);
  const torch::Tensor rows = torch::arange(x.size(0), torch::TensorOptions().dtype(torch::kInt64));
  return torch::matmul(x.index({rows, pos}), text_projection);
}

torch::Tensor ClipModelImpl::forward(const torch::Tensor& images, const torch::Tensor& tokens) {
  const torch::Tensor img = torch::nn::functional::normalize(EncodeImage(images), torch::nn::functional::NormalizeFuncOptions().dim(-1));
  const torch::Tensor txt = torch::nn::functional::normalize(EncodeText(tokens), torch::nn::functional::NormalizeFuncOptions().dim(-1));
  return logit_scale.exp() * torch::matmul(img, txt.t());
}

torch::Tensor PreprocessImages(const torch::Tensor& rgb, const ClipConfig& c) {
  const int64_t s = c.image_resolution;
  if (rgb.scalar_type() != torch::kUInt8 || rgb.dim() != 5 || rgb.size(1) != c.num_views || rgb.size(2) != s ||
      rgb.size(3) != s || rgb.size(4) != 3) {
    throw Error("VLM images: expected uint8 [B, " + std::to_string(c.num_views) + ", " + std::to_string(s) + ", " +
                std::to_string(s) + ", 3] (RGB views as rendered), got " + std::string(c10::toString(rgb.scalar_type())) +
                " " + c10::str(rgb.sizes()));
  }
  // One affine pass on the contiguous HWC floats (x/255 - mean)/std = x*a + b, then one transpose
  // copy: much faster than normalising the permuted view, which strides through memory.
  std::vector<float> a(3), b(3);
  for (int k = 0; k < 3; ++k) {
    a[static_cast<std::size_t>(k)] = static_cast<float>(1.0 / (255.0 * c.image_std[static_cast<std::size_t>(k)]));
    b[static_cast<std::size_t>(k)] = static_cast<float>(-c.image_mean[static_cast<std::size_t>(k)] / c.image_std[static_cast<std::size_t>(k)]);
  }
  const torch::Tensor x = torch::addcmul(torch::tensor(b), rgb.to(torch::kFloat32), torch::tensor(a));
  return x.permute({0, 1, 4, 2, 3}).contiguous();
}

}  // namespace lcagent::vlm

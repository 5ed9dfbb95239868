#include "policy/policy_net.h"

#include <cmath>

#include <ATen/CPUGeneratorImpl.h>
#include <torch/torch.h>

#include "core/error.h"
#include "policy/action_grid.h"

namespace lcagent::policy {
namespace {

namespace F = torch::nn::functional;

std::string Shape(const torch::Tensor& t) {
  std::string s = "[";
  for (int64_t i = 0; i < t.dim(); ++i) s += (i ? ", " : "") + std::to_string(t.size(i));
  return s + "]";
}

// Checks forward's inputs and returns them as float32.
std::pair<torch::Tensor, torch::Tensor> CheckInputs(const PolicyConfig& c, const torch::Tensor& goal,
                                                    const torch::Tensor& state) {
  if (!goal.defined() || goal.dim() != 2 || goal.size(1) != c.goal_dim) {
    throw Error("policy: goal must be [B, " + std::to_string(c.goal_dim) + "], got " +
                (goal.defined() ? Shape(goal) : std::string("undefined")));
  }
  if (!state.defined() || state.dim() != 2 || state.size(1) != kPolicyStateSize) {
    throw Error("policy: state must be [B, " + std::to_string(kPolicyStateSize) + "], got " +
                (state.defined() ? Shape(state) : std::string("undefined")));
  }
  if (goal.size(0) != state.size(0)) {
    throw Error("policy: goal batch " + std::to_string(goal.size(0)) + " != state batch " +
                std::to_string(state.size(0)));
  }
  if (!torch::isFloatingType(goal.scalar_type()) || !torch::isFloatingType(state.scalar_type())) {
    throw Error("policy: goal and state must be floating tensors");
  }
  return {goal.to(torch::kFloat32), state.to(torch::kFloat32)};
}

// x y z -> x/h, y/h, z/kPolicyZScale on the last axis.
torch::Tensor ScaledXyz(const torch::Tensor& p, double half) {
  return torch::cat({p.narrow(-1, 0, 2) / half, p.narrow(-1, 2, 1) / kPolicyZScale}, -1);
}

}  // namespace

torch::Tensor FourierFrequencies(const PolicyConfig& c) {
  const int b = c.fourier_bands;
  const double top = std::max(1.0, c.grid / 2.0);
  std::vector<float> f(static_cast<std::size_t>(b));
  for (int i = 0; i < b; ++i) f[static_cast<std::size_t>(i)] = float(M_PI * std::pow(top, b > 1 ? double(i) / (b - 1) : 0.0));
  return torch::tensor(f, torch::kFloat32);
}

torch::Tensor FourierFeatures(const torch::Tensor& xy, double workspace_half, const torch::Tensor& freqs) {
  // [..., 2, 1] * [B] -> [..., 2, B]; features grouped per coordinate: sin x (B), cos x (B), sin y, cos y.
  const torch::Tensor ang = (xy / workspace_half).unsqueeze(-1) * freqs;
  return torch::cat({ang.sin(), ang.cos()}, -1).flatten(-2);
}

PolicyBlockImpl::PolicyBlockImpl(int width, int heads_, int tokens_) : heads(heads_), tokens(tokens_) {
  // Additive mask: 0 within a head's L x L block, -1e9 across heads (not a parameter or buffer).
  head_mask = torch::full({heads * tokens, heads * tokens}, -1e9);
  for (int h = 0; h < heads; ++h) head_mask.narrow(0, h * tokens, tokens).narrow(1, h * tokens, tokens).zero_();
  ln_1 = register_module("ln_1", torch::nn::LayerNorm(torch::nn::LayerNormOptions({width})));
  qkv = register_module("qkv", torch::nn::Linear(width, 3 * width));
  out = register_module("out", torch::nn::Linear(width, width));
  ln_2 = register_module("ln_2", torch::nn::LayerNorm(torch::nn::LayerNormOptions({width})));
  fc1 = register_module("fc1", torch::nn::Linear(width, 4 * width));
  fc2 = register_module("fc2", torch::nn::Linear(4 * width, width));
}

torch::Tensor PolicyBlockImpl::forward(const torch::Tensor& x) {
  const int64_t b = x.size(0), l = x.size(1), w = x.size(2), d = w / heads;
  // [B, L, 3W] -> [3, B*H, L, D]
  const torch::Tensor qkv_t = qkv(ln_1(x)).view({b, l, 3, heads, d}).permute({2, 0, 3, 1, 4}).reshape({3, b * heads, l, d});
  // libtorch 1.13's CPU bmm computes a batch of matrices with (contraction x rows x cols) < 400 in
  // one fast inline kernel but otherwise loops over the batch one select + gemm at a time (most of
  // a training step for B*H = 1024 products of 5 x 16 x 5 = 400; README). So the head dimension is cut
  // into chunks small enough for the fast kernel, forward and backward: the sums are the same.
  const int64_t chunk = std::max<int64_t>(1, std::min<int64_t>(d, 399 / std::max<int64_t>(1, l * l)));
  const torch::Tensor q = qkv_t[0] * (1.0 / std::sqrt(double(d))), k = qkv_t[1], v = qkv_t[2];
  torch::Tensor scores;
  for (int64_t c0 = 0; c0 < d; c0 += chunk) {
    const int64_t n = std::min(chunk, d - c0);
    const torch::Tensor part = torch::bmm(q.narrow(2, c0, n), k.narrow(2, c0, n).transpose(1, 2));
    scores = scores.defined() ? scores + part : part;
  }
  const torch::Tensor att = torch::softmax(scores, -1);  // [B*H, L, L]
  std::vector<torch::Tensor> parts;
  for (int64_t c0 = 0; c0 < d; c0 += chunk) parts.push_back(torch::bmm(att, v.narrow(2, c0, std::min(chunk, d - c0))));
  const torch::Tensor mixed = torch::cat(parts, 2).view({b, heads, l, d}).transpose(1, 2).reshape({b, l, w});
  torch::Tensor y = x + out(mixed);
  return y + fc2(F::gelu(fc1(ln_2(y))));
}

PolicyNetImpl::PolicyNetImpl(const PolicyConfig& c, uint64_t seed) : config(c) {
  config.Validate();
  const int w = c.width, nf = 4 * c.fourier_bands;
  goal_proj = register_module("goal_proj", torch::nn::Linear(c.goal_dim, w));
  effector_proj = register_module("effector_proj", torch::nn::Linear(nf + 3 + 3, w));
  object_proj = register_module("object_proj", torch::nn::Linear(nf + 3 + 1, w));
  type_embedding = register_parameter("type_embedding", torch::zeros({kPolicyTokens, w}));
  blocks = register_module("blocks", torch::nn::ModuleList());
  for (int i = 0; i < c.layers; ++i) blocks->push_back(PolicyBlock(w, c.heads, kPolicyTokens));
  ln_final = register_module("ln_final", torch::nn::LayerNorm(torch::nn::LayerNormOptions({w})));
  query_proj = register_module("query_proj", torch::nn::Linear(w, w));
  cell_proj = register_module("cell_proj", torch::nn::Linear(nf, w));
  cell_bias = register_parameter("cell_bias", torch::zeros({c.grid * c.grid}));
  if (c.mixture_head()) mixture_proj = register_module("mixture_proj", torch::nn::Linear(w, 4 * c.components));
  if (c.pointer_head()) {
    pointer_query = register_module("pointer_query", torch::nn::Linear(w, w));
    pointer_key = register_module("pointer_key", torch::nn::Linear(w, w));
    pointer_prior = register_module("pointer_prior", torch::nn::Linear(c.goal_dim + 3, 3));
    pointer_log_sigma = register_parameter("pointer_log_sigma", torch::full({1}, std::log(0.015)));
    uniform_logit = register_parameter("uniform_logit", torch::zeros({1}));
  }
  // Fixed features of the cell centres (ActionGrid::CenterOf), row-major.
  const ActionGrid grid{c.grid, c.workspace_half};
  std::vector<float> centres;
  centres.reserve(static_cast<std::size_t>(2 * grid.cells()));
  for (int cell = 0; cell < grid.cells(); ++cell) {
    const auto xy = grid.CenterOf(cell);
    centres.push_back(float(xy[0]));
    centres.push_back(float(xy[1]));
  }
  fourier_freqs = register_buffer("fourier_freqs", FourierFrequencies(c));
  cell_features = register_buffer(
      "cell_features",
      FourierFeatures(torch::tensor(centres, torch::kFloat32).view({grid.cells(), 2}), c.workspace_half, fourier_freqs));
  cell_centres = register_buffer("cell_centres", torch::tensor(centres, torch::kFloat32).view({grid.cells(), 2}));
  InitParameters(seed);
}

void PolicyNetImpl::InitParameters(uint64_t seed) {
  torch::NoGradGuard no_grad;
  torch::Generator gen = at::make_generator<at::CPUGeneratorImpl>(seed);
  for (const auto& m : modules(/*include_self=*/false)) {
    if (auto* lin = m->as<torch::nn::Linear>()) {
      const double bound = 1.0 / std::sqrt(double(lin->weight.size(1)));
      lin->weight.uniform_(-bound, bound, gen);
      if (lin->bias.defined()) lin->bias.uniform_(-bound, bound, gen);
    } else if (auto* ln = m->as<torch::nn::LayerNorm>()) {
      ln->weight.fill_(1.0);
      ln->bias.zero_();
    }
  }
  type_embedding.normal_(0.0, config.type_init, gen);
  cell_bias.zero_();
  if (!config.pointer_head()) return;
  pointer_log_sigma.fill_(std::log(0.015));
  uniform_logit.zero_();
  pointer_prior->weight.zero_();
  pointer_prior->bias.zero_();
}

torch::Tensor PolicyNetImpl::Encode(const torch::Tensor& goal_in, const torch::Tensor& state_in) {
  const auto [goal, state] = CheckInputs(config, goal_in, state_in);
  return query_proj(Tokens(goal, state).select(1, 0));
}

torch::Tensor PolicyNetImpl::Tokens(const torch::Tensor& goal, const torch::Tensor& state) {
  const int64_t b = state.size(0);
  const double h = config.workspace_half;
  const torch::Tensor objects = state.narrow(1, 0, 9).view({b, 3, 3});
  const torch::Tensor ee = state.narrow(1, 9, 3);
  const torch::Tensor held = state.narrow(1, 12, 3);
  const torch::Tensor obj_in = torch::cat(
      {FourierFeatures(objects.narrow(-1, 0, 2), h, fourier_freqs), ScaledXyz(objects, h), held.unsqueeze(-1)}, -1);
  const torch::Tensor ee_in = torch::cat({FourierFeatures(ee.narrow(-1, 0, 2), h, fourier_freqs), ScaledXyz(ee, h), held}, -1);
  torch::Tensor x = torch::cat({goal_proj(goal).unsqueeze(1), effector_proj(ee_in).unsqueeze(1), object_proj(obj_in)}, 1) +
                    type_embedding;
  for (const auto& block : *blocks) x = block->as<PolicyBlock>()->forward(x);
  return ln_final(x);
}

torch::Tensor PolicyNetImpl::CellKeys() { return cell_proj(cell_features); }

torch::Tensor MixtureLogSigma(const torch::Tensor& a) {
  const double lo = std::log(kMixtureMinSigma), hi = std::log(kMixtureMaxSigma);
  return lo + (hi - lo) * torch::sigmoid(a + MixtureSigmaOffset());
}

double MixtureSigmaOffset() {
  const double lo = std::log(kMixtureMinSigma), hi = std::log(kMixtureMaxSigma);
  const double u = (std::log(kMixtureInitSigma) - lo) / (hi - lo);
  return std::log(u / (1.0 - u));
}

torch::Tensor PolicyNetImpl::MixtureLogits(const torch::Tensor& t0) {
  const int64_t b = t0.size(0), m = config.components;
  const torch::Tensor out = mixture_proj(t0).view({b, m, 4});
  const torch::Tensor mu = config.workspace_half * torch::tanh(out.narrow(2, 0, 2));  // [B, M, 2]
  const torch::Tensor log_sigma = MixtureLogSigma(out.select(2, 2));  // [B, M]
  const torch::Tensor log_pi = torch::log_softmax(out.select(2, 3), 1);                                 // [B, M]
  const torch::Tensor d2 = (mu.unsqueeze(2) - cell_centres.view({1, 1, -1, 2})).pow(2).sum(-1);       // [B, M, KK]
  const torch::Tensor inv_two_var = 0.5 * torch::exp(-2.0 * log_sigma);
  return torch::logsumexp((log_pi - 2.0 * log_sigma).unsqueeze(-1) - d2 * inv_two_var.unsqueeze(-1), 1);  // [B, KK]
}

PolicyNetImpl::Head PolicyNetImpl::HeadTerms(const torch::Tensor& goal, const torch::Tensor& state) {
  Head h;
  const torch::Tensor tokens = Tokens(goal, state);  // [B, 5, W]
  h.t0 = tokens.select(1, 0);
  // Object scores: token 0's pointer query against the keys of tokens 2..4 (red, green, blue).
  const torch::Tensor keys = pointer_key(tokens.narrow(1, 2, 3));  // [B, 3, W]
  const torch::Tensor scores =
      (keys * pointer_query(h.t0).unsqueeze(1)).sum(-1) / std::sqrt(double(config.width)) +
      pointer_prior(torch::cat({goal, state.narrow(1, 12, 3)}, 1));  // [B, 3]
  torch::Tensor xy = torch::stack({state.narrow(1, 0, 2), state.narrow(1, 3, 2), state.narrow(1, 6, 2)}, 1);
  // Holding an object, the tool carries it at an offset (where the suction cup met its top face):
  // to set it down on object e the tool must go to xy_e + (tool - held), so the blobs move by that.
  const torch::Tensor held = state.narrow(1, 12, 3);                            // [B, 3] one-hot
  const torch::Tensor held_xy = (held.unsqueeze(-1) * xy).sum(1);               // [B, 2]
  const torch::Tensor carrying = held.sum(1, /*keepdim=*/true).clamp_max(1.0);  // [B, 1]
  h.xy = xy + ((state.narrow(1, 9, 2) - held_xy) * carrying).unsqueeze(1);
  // The held object's own blob would sit under the tool: "set it down where it hangs", a wasted
  // step that greedy policies fell into (README: measured), so it is
  // masked while carrying. -1e4 rather than -inf keeps logsumexp and its gradient finite.
  h.scores = scores - 1e4 * held;
  h.inv_two_var = 0.5 * torch::exp(-2.0 * pointer_log_sigma);
  return h;
}

torch::Tensor PolicyNetImpl::forward(const torch::Tensor& goal_in, const torch::Tensor& state_in) {
  const auto [goal, state] = CheckInputs(config, goal_in, state_in);
  if (config.grid_head()) return torch::addmm(cell_bias, query_proj(Tokens(goal, state).select(1, 0)), CellKeys().t());
  if (config.mixture_head()) return MixtureLogits(Tokens(goal, state).select(1, 0));
  const int64_t b = state.size(0);
  const Head h = HeadTerms(goal, state);
  // The free map (Fourier query x cell keys + per-cell bias) or, by default, one learned constant.
  const torch::Tensor fourier = config.free_map ? torch::addmm(cell_bias, query_proj(h.t0), CellKeys().t())
                                                : uniform_logit.expand({b, config.grid * config.grid});  // [B, KK]
  const torch::Tensor d2 = (h.xy.unsqueeze(2) - cell_centres.view({1, 1, -1, 2})).pow(2).sum(-1);  // [B, 3, KK]
  const torch::Tensor blobs = h.scores.unsqueeze(-1) - d2 * h.inv_two_var;                        // [B, 3, KK]
  return torch::logsumexp(torch::cat({fourier.unsqueeze(1), blobs}, 1), 1);
}

torch::Tensor PolicyNetImpl::LogProb(const torch::Tensor& goal_in, const torch::Tensor& state_in,
                                     const torch::Tensor& cells_in) {
  const auto [goal, state] = CheckInputs(config, goal_in, state_in);
  const int64_t b = state.size(0), k = config.grid;
  if (!cells_in.defined() || cells_in.dim() != 1 || cells_in.size(0) != b) {
    throw Error("policy: cells must be [" + std::to_string(b) + "], got " +
                (cells_in.defined() ? Shape(cells_in) : std::string("undefined")));
  }
  const torch::Tensor cells = cells_in.to(torch::kInt64);
  if (!config.pointer_head() || config.free_map) {
    return torch::log_softmax(forward(goal, state), 1).gather(1, cells.unsqueeze(1)).squeeze(1);
  }
  const Head h = HeadTerms(goal, state);
  // Blob e summed over the grid factorises over the axes, because the cell centres form a product
  // grid: sum_c exp(-|c - p|^2 / 2s^2) = (sum_col exp(-(x_col - p_x)^2 / 2s^2)) (sum_row ... y).
  const torch::Tensor axis = cell_centres.narrow(0, 0, k).select(1, 0);  // x of the columns = y of the rows
  const torch::Tensor ax = -(h.xy.unsqueeze(-1) - axis.view({1, 1, 1, k})).pow(2) * h.inv_two_var;  // [B, 3, 2, K]
  const torch::Tensor log_mass = h.scores + torch::logsumexp(ax, -1).sum(-1);                      // [B, 3]
  const torch::Tensor u = uniform_logit.expand({b, 1});
  const torch::Tensor log_z = torch::logsumexp(torch::cat({u + std::log(double(k * k)), log_mass}, 1), 1);  // [B]
  // The logit of each row's own cell: the same logsumexp as forward, at that cell only.
  const torch::Tensor centre = cell_centres.index_select(0, cells);                         // [B, 2]
  const torch::Tensor d2 = (h.xy - centre.unsqueeze(1)).pow(2).sum(-1);                      // [B, 3]
  const torch::Tensor logit = torch::logsumexp(torch::cat({u, h.scores - d2 * h.inv_two_var}, 1), 1);  // [B]
  return logit - log_z;
}

PolicyNet MakePolicyNet(const PolicyConfig& config, uint64_t seed) { return PolicyNet(config, seed); }

PolicyNet ClonePolicyNet(const PolicyNet& net) {
  PolicyNet copy(net->config, 0);
  torch::NoGradGuard no_grad;
  const auto src_p = net->named_parameters(true), src_b = net->named_buffers(true);
  auto dst_p = copy->named_parameters(true), dst_b = copy->named_buffers(true);
  for (const auto& p : src_p) dst_p[p.key()].copy_(p.value());
  for (const auto& b : src_b) dst_b[b.key()].copy_(b.value());
  copy->train(net->is_training());
  return copy;
}

int64_t ParameterCount(const PolicyNet& net) {
  int64_t n = 0;
  for (const auto& p : net->parameters()) n += p.numel();
  return n;
}

}  // namespace lcagent::policy

#include "policy/policy_kernel.h"

#include <algorithm>
#include <cmath>
#include <cstring>

#include <torch/torch.h>

#include "core/error.h"

namespace lcagent::policy {
namespace {

std::vector<float> Floats(const torch::Tensor& t) {
  const torch::Tensor c = t.detach().to(torch::kFloat32).contiguous();
  return std::vector<float>(c.data_ptr<float>(), c.data_ptr<float>() + c.numel());
}

// Weights are stored transposed ([in, out]): y += x_i * column i is a loop over contiguous
// outputs that the compiler vectorises without reordering any sum.
PolicyKernel::Linear CopyLinear(const torch::nn::Linear& l) {
  PolicyKernel::Linear k;
  k.out = static_cast<int>(l->weight.size(0));
  k.in = static_cast<int>(l->weight.size(1));
  k.weight = Floats(l->weight.t());
  if (l->bias.defined()) k.bias = Floats(l->bias);
  return k;
}

PolicyKernel::LayerNorm CopyLayerNorm(const torch::nn::LayerNorm& n) { return {Floats(n->weight), Floats(n->bias)}; }

// Eight floats (GCC vector extension): 2 SSE or 1 AVX register, whichever the clone targets.
typedef float Float8 __attribute__((vector_size(32)));

// (By reference: a returned 32-byte vector is passed differently with and without AVX; inlined
// into both versions of the kernel either way.)
__attribute__((always_inline)) inline void Load8(Float8& v, const float* p) { std::memcpy(&v, p, sizeof v); }

// y[r] = W x[r] + b for R rows (x [R, in], y [R, out]), 16 outputs of every row at a time held
// in registers across all inputs, so each weight is loaded once for all R rows. Inlined into an
// AVX2 and a baseline version below.
template <int R>
__attribute__((always_inline)) inline void ApplyRowsBody(const PolicyKernel::Linear& l, const float* x, float* y) {
  const float* w = l.weight.data();
  const int in = l.in, out = l.out;
  int o0 = 0;
  for (; o0 + 16 <= out; o0 += 16) {
    Float8 lo[R], hi[R];
    Float8 b_lo{}, b_hi{};
    if (!l.bias.empty()) Load8(b_lo, l.bias.data() + o0), Load8(b_hi, l.bias.data() + o0 + 8);
    for (int r = 0; r < R; ++r) lo[r] = b_lo, hi[r] = b_hi;
    const float* col = w + o0;
    for (int i = 0; i < in; ++i, col += out) {
      Float8 c_lo, c_hi;
      Load8(c_lo, col), Load8(c_hi, col + 8);
      for (int r = 0; r < R; ++r) {
        const float xi = x[r * in + i];
        lo[r] += xi * c_lo;
        hi[r] += xi * c_hi;
      }
    }
    for (int r = 0; r < R; ++r) {
      std::memcpy(y + r * out + o0, &lo[r], sizeof(Float8));
      std::memcpy(y + r * out + o0 + 8, &hi[r], sizeof(Float8));
    }
  }
  for (; o0 < out; ++o0) {
    for (int r = 0; r < R; ++r) {
      float acc = l.bias.empty() ? 0.0f : l.bias[std::size_t(o0)];
      for (int i = 0; i < in; ++i) acc += x[r * in + i] * w[std::ptrdiff_t(i) * out + o0];
      y[r * out + o0] = acc;
    }
  }
}

// The same body compiled for AVX2 (no FMA: the sums round as the baseline's do) and for the
// baseline, chosen per call from the CPU. Not target_clones: its ifunc resolver runs while the
// program is being relocated, before ThreadSanitizer's runtime exists (a SIGSEGV at start), and
// clang cannot multiversion a template.
template <int R>
__attribute__((target("avx2"))) void ApplyRowsAvx2(const PolicyKernel::Linear& l, const float* x, float* y) {
  ApplyRowsBody<R>(l, x, y);
}
template <int R>
void ApplyRowsBaseline(const PolicyKernel::Linear& l, const float* x, float* y) {
  ApplyRowsBody<R>(l, x, y);
}

bool CpuHasAvx2() {
  static const bool has = __builtin_cpu_supports("avx2");
  return has;
}

template <int R>
void ApplyRows(const PolicyKernel::Linear& l, const float* x, float* y) {
  return CpuHasAvx2() ? ApplyRowsAvx2<R>(l, x, y) : ApplyRowsBaseline<R>(l, x, y);
}

// `rows` rows of x [rows, in] -> y [rows, out].
void Apply(const PolicyKernel::Linear& l, const float* x, float* y, int rows = 1) {
  switch (rows) {
    case 1: return ApplyRows<1>(l, x, y);
    case 3: return ApplyRows<3>(l, x, y);
    case 5: return ApplyRows<5>(l, x, y);
    default:
      for (int r = 0; r < rows; ++r) ApplyRows<1>(l, x + r * l.in, y + r * l.out);
  }
}

// torch::nn::LayerNorm's default: biased variance, eps 1e-5.
void Normalize(const PolicyKernel::LayerNorm& n, const float* x, float* y, int w) {
  float mean = 0.0f;
  for (int i = 0; i < w; ++i) mean += x[i];
  mean /= float(w);
  float var = 0.0f;
  for (int i = 0; i < w; ++i) var += (x[i] - mean) * (x[i] - mean);
  const float inv = 1.0f / std::sqrt(var / float(w) + 1e-5f);
  for (int i = 0; i < w; ++i) y[i] = (x[i] - mean) * inv * n.weight[std::size_t(i)] + n.bias[std::size_t(i)];
}

// A position's features as the network's tokens take them: F(xy) of policy_net.h (sin x (B),
// cos x (B), sin y (B), cos y (B)), then x/h, y/h, z/kPolicyZScale (its ScaledXyz); 4 B + 3 floats.
void PositionFeatures(const float* p, float half, const std::vector<float>& freqs, float* out) {
  const int b = static_cast<int>(freqs.size());
  const float u[2] = {p[0] / half, p[1] / half};
  for (int axis = 0; axis < 2; ++axis) {
    for (int i = 0; i < b; ++i) {
      const float ang = u[axis] * freqs[std::size_t(i)];
      out[axis * 2 * b + i] = std::sin(ang);
      out[axis * 2 * b + b + i] = std::cos(ang);
    }
  }
  out[4 * b] = u[0], out[4 * b + 1] = u[1], out[4 * b + 2] = p[2] / float(kPolicyZScale);
}

}  // namespace

PolicyKernel::PolicyKernel(const PolicyNetImpl& net) : config_(net.config) {
  torch::NoGradGuard no_grad;
  goal_proj_ = CopyLinear(net.goal_proj);
  effector_proj_ = CopyLinear(net.effector_proj);
  object_proj_ = CopyLinear(net.object_proj);
  query_proj_ = CopyLinear(net.query_proj);
  if (config_.mixture_head()) mixture_proj_ = CopyLinear(net.mixture_proj);
  if (config_.pointer_head()) {
    pointer_query_ = CopyLinear(net.pointer_query);
    pointer_key_ = CopyLinear(net.pointer_key);
    pointer_prior_ = CopyLinear(net.pointer_prior);
  }
  type_embedding_ = Floats(net.type_embedding);
  for (const auto& m : *net.blocks) {
    const auto* b = m->as<PolicyBlockImpl>();
    if (b == nullptr) throw Error("policy kernel: a block of the network is not a PolicyBlock");
    blocks_.push_back({CopyLayerNorm(b->ln_1), CopyLayerNorm(b->ln_2), CopyLinear(b->qkv), CopyLinear(b->out),
                       CopyLinear(b->fc1), CopyLinear(b->fc2)});
  }
  ln_final_ = CopyLayerNorm(net.ln_final);
  freqs_ = Floats(net.fourier_freqs);
  cell_centres_ = Floats(net.cell_centres);
  if (config_.free_map || config_.grid_head()) {
    cell_keys_ = Floats(torch::addmm(net.cell_proj->bias, net.cell_features, net.cell_proj->weight.t()));  // CellKeys()
    cell_bias_ = Floats(net.cell_bias);
  }
  if (!config_.pointer_head()) return;
  inv_two_var_ = (0.5 * torch::exp(-2.0 * net.pointer_log_sigma)).item<float>();
  uniform_logit_ = net.uniform_logit.item<float>();
}

void PolicyKernel::Logits(const float* goal, const std::array<float, kPolicyStateSize>& state,
                          std::vector<float>& logits, Scratch& s) const {
  const int w = config_.width, heads = config_.heads, d = w / heads, nf = 4 * config_.fourier_bands;
  constexpr int kTokens = kPolicyTokens;
  const float half = float(config_.workspace_half);
  const float* held = state.data() + 12;
  s.x.resize(std::size_t(kTokens * w));  // every row written by its projection below
  s.h.resize(std::size_t(kTokens * w));
  s.in.resize(std::size_t(std::max(3 * (nf + 4), config_.goal_dim + 3)));

  // Tokens: goal, effector, red, green, blue, each plus its type embedding.
  Apply(goal_proj_, goal, s.x.data());
  PositionFeatures(state.data() + 9, half, freqs_, s.in.data());
  for (int j = 0; j < 3; ++j) s.in[std::size_t(nf + 3 + j)] = held[j];
  Apply(effector_proj_, s.in.data(), s.x.data() + w);
  const int obj_in = nf + 4;
  for (int e = 0; e < 3; ++e) {
    float* in = s.in.data() + e * obj_in;
    PositionFeatures(state.data() + 3 * e, half, freqs_, in);
    in[nf + 3] = held[e];
  }
  Apply(object_proj_, s.in.data(), s.x.data() + 2 * w, 3);
  for (int i = 0; i < kTokens * w; ++i) s.x[std::size_t(i)] += type_embedding_[std::size_t(i)];

  // Pre-LN blocks: x += out(MHA(ln_1(x))); x += fc2(GELU(fc1(ln_2(x)))).
  s.qkv.resize(std::size_t(kTokens * 3 * w));
  s.mixed.resize(std::size_t(kTokens * w));
  s.tmp.resize(std::size_t(kTokens * w));
  s.mlp.resize(std::size_t(kTokens * 4 * w));
  const float scale = float(1.0 / std::sqrt(double(d)));
  for (const Block& b : blocks_) {
    for (int t = 0; t < kTokens; ++t) Normalize(b.ln_1, s.x.data() + t * w, s.h.data() + t * w, w);
    Apply(b.qkv, s.h.data(), s.qkv.data(), kTokens);
    for (int hd = 0; hd < heads; ++hd) {
      for (int i = 0; i < kTokens; ++i) {
        const float* q = s.qkv.data() + i * 3 * w + hd * d;
        float att[kTokens];
        float top = -INFINITY;
        for (int j = 0; j < kTokens; ++j) {
          const float* k = s.qkv.data() + j * 3 * w + w + hd * d;
          float dot = 0.0f;
          for (int c = 0; c < d; ++c) dot += (q[c] * scale) * k[c];
          att[j] = dot;
          top = std::max(top, dot);
        }
        float total = 0.0f;
        for (int j = 0; j < kTokens; ++j) total += (att[j] = std::exp(att[j] - top));
        float* m = s.mixed.data() + i * w + hd * d;
        std::fill(m, m + d, 0.0f);
        for (int j = 0; j < kTokens; ++j) {
          const float a = att[j] / total;
          const float* v = s.qkv.data() + j * 3 * w + 2 * w + hd * d;
          for (int c = 0; c < d; ++c) m[c] += a * v[c];
        }
      }
    }
    Apply(b.out, s.mixed.data(), s.tmp.data(), kTokens);
    for (int i = 0; i < kTokens * w; ++i) s.x[std::size_t(i)] += s.tmp[std::size_t(i)];
    for (int t = 0; t < kTokens; ++t) Normalize(b.ln_2, s.x.data() + t * w, s.h.data() + t * w, w);
    Apply(b.fc1, s.h.data(), s.mlp.data(), kTokens);
    for (float& v : s.mlp) v = 0.5f * v * (1.0f + std::erf(v * float(M_SQRT1_2)));
    Apply(b.fc2, s.mlp.data(), s.tmp.data(), kTokens);
    for (int i = 0; i < kTokens * w; ++i) s.x[std::size_t(i)] += s.tmp[std::size_t(i)];
  }
  for (int t = 0; t < kTokens; ++t) Normalize(ln_final_, s.x.data() + t * w, s.h.data() + t * w, w);

  const float* t0 = s.h.data();
  float* qbuf = s.tmp.data();  // free again: [W] query, then [3, W] keys
  float* kbuf = s.tmp.data() + w;
  const int k = config_.grid, cells = k * k;
  logits.resize(std::size_t(cells));
  // The free map query_proj(t0) . cell_keys[c] + cell_bias[c] into logits (grid head, free map).
  auto free_map = [&] {
    Apply(query_proj_, t0, qbuf);
    for (int c = 0; c < cells; ++c) {
      const float* key_c = cell_keys_.data() + static_cast<std::ptrdiff_t>(c) * w;
      float dot = 0.0f;
      for (int i = 0; i < w; ++i) dot += qbuf[i] * key_c[i];
      logits[std::size_t(c)] = cell_bias_[std::size_t(c)] + dot;
    }
  };
  if (config_.grid_head()) return free_map();  // the free map is the logits
  if (config_.mixture_head()) return MixtureLogits(t0, logits, s);
  // Pointer head: object scores from token 0 against tokens 2..4, plus the prior path.
  float prior[3];
  Apply(pointer_query_, t0, qbuf);
  std::copy(goal, goal + config_.goal_dim, s.in.begin());
  for (int j = 0; j < 3; ++j) s.in[std::size_t(config_.goal_dim + j)] = held[j];
  Apply(pointer_prior_, s.in.data(), prior);
  float score[3], px[3], py[3];
  const float carrying = std::min(1.0f, held[0] + held[1] + held[2]);
  const float held_x = held[0] * state[0] + held[1] * state[3] + held[2] * state[6];
  const float held_y = held[0] * state[1] + held[1] * state[4] + held[2] * state[7];
  Apply(pointer_key_, s.h.data() + 2 * w, kbuf, 3);  // red, green, blue
  for (int e = 0; e < 3; ++e) {
    float dot = 0.0f;
    for (int i = 0; i < w; ++i) dot += kbuf[e * w + i] * qbuf[i];
    score[e] = dot / float(std::sqrt(double(w))) + prior[e] - 1e4f * held[e];
    px[e] = state[std::size_t(3 * e)] + (state[9] - held_x) * carrying;
    py[e] = state[std::size_t(3 * e + 1)] + (state[10] - held_y) * carrying;
  }
  // logits[c] = logsumexp(map[c], blob_e[c]) with blob_e[c] = score_e - ((x_c - px_e)^2 + (y_c - py_e)^2) / 2s^2.
  // The cell centres form a product grid (column x, row y), so with one shift M >= every term,
  //   exp(blob_e[c] - M) = exp(score_e - M) * gx_e[col] * gy_e[row],
  // and a cell costs one log instead of four exps. A cell whose sum underflows (every term far
  // below M) is recomputed with its own maximum.
  float* map = logits.data();  // the map first, then overwritten by the logits
  if (config_.free_map) {
    free_map();
  } else {
    std::fill(map, map + cells, uniform_logit_);
  }
  float shift = std::max(std::max(score[0], score[1]), score[2]);
  for (int c = 0; c < cells; ++c) shift = std::max(shift, map[c]);
  s.mlp.resize(std::max(s.mlp.size(), std::size_t(6 * k)));
  float* gx = s.mlp.data();  // [3, K] then gy [3, K]
  float* gy = gx + 3 * k;
  float mass[3];
  for (int e = 0; e < 3; ++e) {
    mass[e] = std::exp(score[e] - shift);
    for (int i = 0; i < k; ++i) {
      // Column i's x equals row i's y (ActionGrid::CenterOf: a square grid, row-major).
      const float dx = px[e] - cell_centres_[std::size_t(2 * i)], dy = py[e] - cell_centres_[std::size_t(2 * i * k + 1)];
      gx[e * k + i] = std::exp(-dx * dx * inv_two_var_);
      gy[e * k + i] = std::exp(-dy * dy * inv_two_var_);
    }
  }
  constexpr float kTiny = 1e-30f;
  for (int row = 0; row < k; ++row) {
    const float ry[3] = {mass[0] * gy[row], mass[1] * gy[k + row], mass[2] * gy[2 * k + row]};
    for (int col = 0; col < k; ++col) {
      const int c = row * k + col;
      const float sum = std::exp(map[c] - shift) + ry[0] * gx[col] + ry[1] * gx[k + col] + ry[2] * gx[2 * k + col];
      if (sum > kTiny) {
        map[c] = shift + std::log(sum);
        continue;
      }
      float v[4] = {map[c], 0, 0, 0};
      for (int e = 0; e < 3; ++e) {
        const float dx = px[e] - cell_centres_[std::size_t(2 * c)], dy = py[e] - cell_centres_[std::size_t(2 * c + 1)];
        v[1 + e] = score[e] - (dx * dx + dy * dy) * inv_two_var_;
      }
      const float top = std::max(std::max(v[0], v[1]), std::max(v[2], v[3]));
      map[c] = top + std::log(std::exp(v[0] - top) + std::exp(v[1] - top) + std::exp(v[2] - top) + std::exp(v[3] - top));
    }
  }
}

void PolicyKernel::MixtureLogits(const float* t0, std::vector<float>& logits, Scratch& s) const {
  const int m = config_.components, k = config_.grid, cells = k * k;
  const float half = float(config_.workspace_half);
  s.tmp.resize(std::max(s.tmp.size(), std::size_t(4 * m)));
  float* out = s.tmp.data();
  Apply(mixture_proj_, t0, out);
  // Per component: centre, 1 / (2 s^2) and log pi - 2 log s (policy_net.h).
  s.mlp.resize(std::max(s.mlp.size(), std::size_t(2 * m * k + 4 * m)));
  float* gx = s.mlp.data();  // [M, K] then gy [M, K]
  float* gy = gx + m * k;
  float* mx = gy + m * k;    // [M] centres x, y, 1/(2 s^2), log weight
  float* my = mx + m;
  float* inv = my + m;
  float* logw = inv + m;
  const float lo = float(std::log(kMixtureMinSigma)), hi = float(std::log(kMixtureMaxSigma));
  const float offset = float(MixtureSigmaOffset());
  float top_w = -INFINITY;
  for (int j = 0; j < m; ++j) top_w = std::max(top_w, out[4 * j + 3]);
  float z = 0.0f;
  for (int j = 0; j < m; ++j) z += std::exp(out[4 * j + 3] - top_w);
  const float log_z = top_w + std::log(z);
  for (int j = 0; j < m; ++j) {
    mx[j] = half * std::tanh(out[4 * j]);
    my[j] = half * std::tanh(out[4 * j + 1]);
    const float log_sigma = lo + (hi - lo) / (1.0f + std::exp(-(out[4 * j + 2] + offset)));
    inv[j] = 0.5f * std::exp(-2.0f * log_sigma);
    logw[j] = out[4 * j + 3] - log_z - 2.0f * log_sigma;
  }
  // logits[c] = logsumexp_m(logw_m - ((x_c - mx_m)^2 + (y_c - my_m)^2) inv_m). The cells form a
  // product grid, so with one shift S >= every term, exp(term - S) = exp(logw_m - S) gx_m[col]
  // gy_m[row]; a cell whose sum underflows is recomputed with its own maximum (as the pointer head).
  float shift = -INFINITY;
  for (int j = 0; j < m; ++j) shift = std::max(shift, logw[j]);
  s.qkv.resize(std::max(s.qkv.size(), std::size_t(m)));
  float* mass = s.qkv.data();
  for (int j = 0; j < m; ++j) {
    mass[j] = std::exp(logw[j] - shift);
    for (int i = 0; i < k; ++i) {
      // Column i's x equals row i's y (ActionGrid::CenterOf: a square grid, row-major).
      const float dx = mx[j] - cell_centres_[std::size_t(2 * i)], dy = my[j] - cell_centres_[std::size_t(2 * i * k + 1)];
      gx[j * k + i] = std::exp(-dx * dx * inv[j]);
      gy[j * k + i] = std::exp(-dy * dy * inv[j]);
    }
  }
  logits.resize(std::size_t(cells));
  constexpr float kTiny = 1e-30f;
  for (int row = 0; row < k; ++row) {
    for (int col = 0; col < k; ++col) {
      float sum = 0.0f;
      for (int j = 0; j < m; ++j) sum += mass[j] * gx[j * k + col] * gy[j * k + row];
      const int c = row * k + col;
      if (sum > kTiny) {
        logits[std::size_t(c)] = shift + std::log(sum);
        continue;
      }
      float term[16];  // components <= 16 (PolicyConfig::Validate)
      float top = -INFINITY;
      for (int j = 0; j < m; ++j) {
        const float dx = mx[j] - cell_centres_[std::size_t(2 * c)], dy = my[j] - cell_centres_[std::size_t(2 * c + 1)];
        term[j] = logw[j] - (dx * dx + dy * dy) * inv[j];
        top = std::max(top, term[j]);
      }
      float total = 0.0f;
      for (int j = 0; j < m; ++j) total += std::exp(term[j] - top);
      logits[std::size_t(c)] = top + std::log(total);
    }
  }
}

}  // namespace lcagent::policy

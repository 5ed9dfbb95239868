// The policy f_theta(goal, state) -> logits over the K x K action grid (policy/action_grid.h).
//
// Tokens (5, each projected to `width`, plus a learned type embedding, one row per type):
//   0 goal        goal_proj(goal embedding)
//   1 effector    effector_proj([F(ee xy), ee x/h, ee y/h, ee z/0.1, held r, g, b])
//   2-4 objects   object_proj([F(obj xy), x/h, y/h, z/0.1, held flag of that object]) (one shared
//                 projection for red, green, blue; the type embedding tells them apart)
// with h = workspace_half and F the fixed Fourier features of a position normalised to u = xy / h:
//   F(xy) = [sin(pi f_b u_x), cos(pi f_b u_x), sin(pi f_b u_y), cos(pi f_b u_y)] for b = 0..B-1,
//   f_b = (grid/2)^(b / (B-1)) geometric from 1 to grid/2 cycles across the workspace (B = fourier_bands),
// so F has 4 B entries. Then `layers` pre-LN residual blocks
//   x += out(MHA(ln_1(x)));  x += fc2(GELU(fc1(ln_2(x))))   (MLP 4 x width, no mask)
// and the head: a dot product of a projection of the final goal token with a learned projection
// of the SAME Fourier features of every cell centre, plus a learned per-cell bias:
//   logits[b, c] = query_proj(ln_final(x[b, 0])) . cell_proj(F(centre_c)) + cell_bias[c].
// An attention head that copies an object's token into token 0 thus yields a logit map peaked at
// that object's cell: "pick the red cube" and "place on the blue cube" are easy to represent.
//
// The pointer head. Learning "copy red's position" through the Fourier map takes thousands of
// distinct scenes; the early rounds of Collect & Infer have a few hundred, most of whose actions
// are exploration noise (few greedy picks hit red after BC on them: README). So the final logits mix that map with one Gaussian blob per object
// (red, green, blue), each weighted by a learned score:
//   s_e       = pointer_query(t_0) . pointer_key(t_e) / sqrt(W) + pointer_prior([goal, held])_e   e = 2..4
// (tokens after ln_final; the prior is a direct linear path from the goal and the held object to
// the choice, which position-dominated tokens learned too slowly)
//   blob_e[c] = s_e - |centre_c - p_e|^2 / (2 sigma^2)                  sigma = exp(pointer_log_sigma), init 1.5 cm
//   p_e       = xy_e, or xy_e + (xy_tool - xy_held) while an object is held (the tool carries it at an
//               offset, so this is where the tool must go for the held object to land on e)
//   logits[c] = logsumexp(map[c], blob_2[c], blob_3[c], blob_4[c])
// except that the held object's own blob is masked while carrying (it would lie under the tool:
// "set it down where it hangs", which trained policies chose for many of their places: README),
// where map is the Fourier map above when free_map is set and one learned constant otherwise (the
// default): with only a few hundred rewarded scenes the free map and its per-cell bias memorise the
// exploration noise of the prefixes (greedy picks on red fell with the per-cell bias and stayed low
// with the free map: README).
// i.e. p(c) is proportional to exp(fourier[c]) + sum_e exp(s_e) N_e(c): a categorical mixture of the free map
// and "act on object e" (every useful pick or place of a stacking task is one). At initialisation
// s_e ~ 0, so the blobs hold ~4% of the mass (each ~12 cells against 1,024) and exploration is close
// to uniform; selecting an object is a 3-way choice that generalises to unseen positions at once.
// (An end-effector blob was tried and dropped: greedy actions collapsed onto the tool's own cell,
// far more often than the buffer's actions lay there: README.)
//
// The grid head (`head = "grid"`, issue 18): the plain head the paper's description implies, with
// no object-centric prior: the free map alone,
//   logits[c] = query_proj(ln_final(x[b, 0])) . cell_proj(F(centre_c)) + cell_bias[c],
// per-cell logits computed from the goal token's output against the fixed Fourier features of
// the cell centres; no blobs, no object scores, no held-object offset or mask (the pointer_* and
// uniform_logit parameters do not exist in it). An untrained grid policy's greedy action is an
// arbitrary cell, not "some object", so a stacking task is as sparse for it as the task itself.
//
// The mixture head (`head = "mixture"`): also no object prior, and the paper's "(x, y) position"
// output made a distribution: M = `components` Gaussians whose centres, widths and weights are
// outputs of the final goal token (a linear map, mixture_proj [W -> 4 M]),
//   mu_m      = workspace_half * tanh(a_m), a_m = out[m, 0:2]        (inside the workspace)
//   log s_m   = log 4 mm + (log 0.3 m - log 4 mm) sigmoid(out[m, 2] + o), o such that s_m = 0.15 m at
//               out = 0 (broad at initialisation; a sigmoid, not a clamp, so no width stops learning)
//   log pi_m  = log_softmax(out[., 3])_m
//   logits[c] = logsumexp_m(log pi_m - 2 log s_m - |centre_c - mu_m|^2 / (2 s_m^2)),
// a discretised Gaussian mixture over the cells. Nothing in it names an object: the network must
// move a centre to where an object is, but a position is a linear function of the tokens' inputs
// (x/h, y/h), so copying one through attention generalises to unseen positions at once, which the
// grid head's Fourier map does not (paper-regime.md). Untrained, the centres lie near the middle
// of the basket and the widths cover most of it: exploration starts near uniform and the greedy
// action is no object in particular.
//
// State vector layout (kPolicyStateSize floats; env/world_state.h StateVector writes it):
//   index  0- 2  red object position   (x, y, z)
//   index  3- 5  green object position (x, y, z)
//   index  6- 8  blue object position  (x, y, z)
//   index  9-11  end-effector position (x, y, z)
//   index 12-14  held object, one-hot  (red, green, blue); all zero when nothing is held
//
// Parameter names (what SavePolicy writes): goal_proj.*, effector_proj.*, object_proj.*,
// type_embedding [5, W], blocks.{i}.{ln_1,qkv,out,ln_2,fc1,fc2}.*, ln_final.*, query_proj.*,
// cell_proj.*, cell_bias [K*K], mixture_proj.* (mixture head); buffers fourier_freqs [B] (pi f_b)
// and cell_features [K*K, 4B].
#pragma once

#include <cstdint>
#include <string>

#include <torch/nn/module.h>
#include <torch/nn/modules/container/modulelist.h>
#include <torch/nn/modules/linear.h>
#include <torch/nn/modules/normalization.h>
#include <torch/nn/pimpl.h>

#include "policy/policy_config.h"

namespace lcagent::policy {

// The fixed Fourier features F of positions xy [..., 2] (metres) -> [..., 4 B] (see the file comment);
// `freqs` holds pi f_b ([B], FourierFrequencies).
torch::Tensor FourierFeatures(const torch::Tensor& xy, double workspace_half, const torch::Tensor& freqs);

// pi f_b for b = 0..B-1, float [B].
torch::Tensor FourierFrequencies(const PolicyConfig& c);

// The mixture head's log width (m) from its raw output `a` (see the file comment), and the offset o.
torch::Tensor MixtureLogSigma(const torch::Tensor& a);
double MixtureSigmaOffset();

// A pre-LN residual block: ln_1, qkv (fused q, k, v), out, ln_2, fc1, fc2.
struct PolicyBlockImpl : torch::nn::Module {
  PolicyBlockImpl(int width, int heads, int tokens);
  // x [B, tokens, W] -> [B, tokens, W] (full attention among the tokens).
  torch::Tensor forward(const torch::Tensor& x);
  int heads, tokens;
  torch::Tensor head_mask;  // [H*L, H*L] additive, blocks the attention across heads (see forward)
  torch::nn::LayerNorm ln_1{nullptr}, ln_2{nullptr};
  torch::nn::Linear qkv{nullptr}, out{nullptr}, fc1{nullptr}, fc2{nullptr};
};
TORCH_MODULE(PolicyBlock);

// The policy network (architecture in the file comment). `seed` makes the initialisation
// deterministic (a local generator; torch's global generator is not used for the values).
struct PolicyNetImpl : torch::nn::Module {
  explicit PolicyNetImpl(const PolicyConfig& config, uint64_t seed = 0);
  // goal [B, goal_dim] float, state [B, 15] float -> logits [B, grid * grid]; throws lcagent::Error on bad shapes.
  torch::Tensor forward(const torch::Tensor& goal, const torch::Tensor& state);
  // log p(cells | goal, state) [B] for cells int [B]: log_softmax(forward)[cells], but without the
  // [B, K*K] map when free_map is off: the blobs' sums over the grid factorise over x and y, so a row
  // costs O(K) instead of O(K^2) (what BC's cross-entropy needs). Same checks as forward.
  torch::Tensor LogProb(const torch::Tensor& goal, const torch::Tensor& state, const torch::Tensor& cells);
  // The head's query for each row: query_proj(ln_final(token 0)), [B, width]. Same checks as forward.
  torch::Tensor Encode(const torch::Tensor& goal, const torch::Tensor& state);
  // The head's cell keys cell_proj(cell_features), [grid * grid, width] (constant in eval: cache it).
  torch::Tensor CellKeys();
  // Re-initialises every parameter from `seed` (Linear: U(+-1/sqrt(fan_in)); LayerNorm 1, 0;
  // type_embedding N(0, type_init); cell_bias 0).
  void InitParameters(uint64_t seed);

  PolicyConfig config;
  torch::nn::Linear goal_proj{nullptr}, effector_proj{nullptr}, object_proj{nullptr};
  torch::Tensor type_embedding;
  torch::nn::ModuleList blocks{nullptr};
  torch::nn::LayerNorm ln_final{nullptr};
  torch::nn::Linear query_proj{nullptr}, cell_proj{nullptr};
  torch::Tensor cell_bias;
  // The pointer head (see the file comment): entity scores from token 0 against tokens 1..4
  // (null / undefined with the grid head).
  torch::nn::Linear pointer_query{nullptr}, pointer_key{nullptr};
  torch::nn::Linear pointer_prior{nullptr};  // [goal, held one-hot] -> a score per object (init 0)
  torch::Tensor pointer_log_sigma;  // log of the blob radius (m), learned
  torch::Tensor uniform_logit;      // the constant map when config.free_map is false
  // The mixture head: [W] -> M x (mu x, mu y, log-width offset, weight logit) (null otherwise).
  torch::nn::Linear mixture_proj{nullptr};
  torch::Tensor fourier_freqs, cell_features, cell_centres;  // buffers; cell_centres [K*K, 2] (m)

 private:
  // The pointer head's parts shared by forward and LogProb.
  struct Head {
    torch::Tensor t0;           // final goal token [B, W]
    torch::Tensor scores;       // object scores, the held one masked [B, 3]
    torch::Tensor xy;           // blob centres [B, 3, 2] (m)
    torch::Tensor inv_two_var;  // 1 / (2 sigma^2) [1]
  };
  Head HeadTerms(const torch::Tensor& goal, const torch::Tensor& state);
  // Final tokens ln_final(x) [B, 5, W] and the state, after the input checks.
  torch::Tensor Tokens(const torch::Tensor& goal, const torch::Tensor& state);
  // The mixture head's logits [B, K*K] from the final goal tokens t0 [B, W].
  torch::Tensor MixtureLogits(const torch::Tensor& t0);
};
TORCH_MODULE(PolicyNet);

// A freshly initialised policy; the same (config, seed) always gives the same weights.
PolicyNet MakePolicyNet(const PolicyConfig& config, uint64_t seed);

// A deep copy (same config, copied parameters and buffers, same train/eval mode), sharing no storage.
PolicyNet ClonePolicyNet(const PolicyNet& net);

// Number of scalar parameters.
int64_t ParameterCount(const PolicyNet& net);

}  // namespace lcagent::policy

// The settings of the policy layer, free of libtorch so that configs, the CLI and their tests can
// name them without compiling torch's headers: the architecture (PolicyConfig, policy_net.h),
// behavioural cloning (BcConfig, bc_trainer.h) and how actors sample (ActConfig, policy_actor.h).
#pragma once

#include <string>

#include <nlohmann/json_fwd.hpp>

#include "core/config_fields.h"

namespace lcagent::policy {

// Architecture of the policy; JSON keys are the field names.
struct PolicyConfig {
  int goal_dim = 128;            // goal embedding size (the VLM's joint space)
  int width = 64;                // token width
  int layers = 2;                // residual blocks
  int heads = 4;                 // attention heads (divide width)
  int grid = 32;                 // K: the action grid is K x K
  double workspace_half = 0.17;  // half side of the action workspace in metres (ActionGrid::half)
  int fourier_bands = 8;         // B: Fourier frequencies per coordinate
  bool free_map = false;         // add the free Fourier map + per-cell bias to the pointer head (policy_net.h)
  std::string head = "pointer";  // "pointer" (object blobs, the default), "grid" (the free map alone) or
                                 // "mixture" (Gaussians placed by the network); policy_net.h describes
                                 // each; free_map is moot for the last two
  int components = 4;            // M: the mixture head's Gaussians
  double type_init = 0.02;       // std of the type embedding's initialisation (what tells red, green and
                                 // blue's tokens apart: the objects share one projection)

  // Throws lcagent::Error naming the first bad field.
  void Validate() const;
  // The head in use (no pointer parameters but with the pointer head).
  bool pointer_head() const { return head == "pointer"; }
  bool grid_head() const { return head == "grid"; }
  bool mixture_head() const { return head == "mixture"; }
};

// The field list of PolicyConfig (core/config_fields.h): JSON keys are the field names.
template <class V>
void VisitFields(PolicyConfig& c, V&& v) {
  v("goal_dim", c.goal_dim, "goal embedding size (the VLM's joint space)");
  v("width", c.width, "token width");
  v("layers", c.layers, "residual blocks");
  v("heads", c.heads, "attention heads (divide width)");
  v("grid", c.grid, "K: the action grid is K x K");
  v("workspace_half", c.workspace_half, "half side of the action workspace in metres");
  v("fourier_bands", c.fourier_bands, "B: Fourier frequencies per coordinate");
  v("free_map", c.free_map, "add the free Fourier map + per-cell bias to the pointer head");
  v("head", c.head,
    "action head: pointer (object blobs), grid (per-cell map) or mixture (Gaussians the network places); the last "
    "two have no object prior");
  v("components", c.components, "mixture head: number of Gaussians");
  v("type_init", c.type_init, "std of the type embedding's initialisation");
}

// The head names PolicyConfig::head accepts, in --help order.
inline constexpr const char* kPolicyHeads[] = {"pointer", "grid", "mixture"};

// The JSON object {"goal_dim": ..., ...} with every field.
nlohmann::json PolicyConfigToJson(const PolicyConfig& c);

// Reads a config object; absent keys keep their defaults; an unknown key, a wrongly typed value or
// an invalid config throws lcagent::Error naming `source` and the key. Validates.
PolicyConfig PolicyConfigFromJson(const nlohmann::json& j, const std::string& source);

// Length of the state vector the policy reads (== env's kStateSize; layout in policy_net.h).
inline constexpr int kPolicyStateSize = 15;

// Number of token types (goal, effector, red, green, blue).
inline constexpr int kPolicyTokens = 5;

// Height scale: z enters the tokens as z / kPolicyZScale.
inline constexpr double kPolicyZScale = 0.1;

// The mixture head's widths (m): at initialisation (out = 0) and the range its sigmoid maps onto.
inline constexpr double kMixtureInitSigma = 0.15;
inline constexpr double kMixtureMinSigma = 0.004;
inline constexpr double kMixtureMaxSigma = 0.3;

// Hyper-parameters of BC.
struct BcConfig {
  double learning_rate = 1e-3;  // Adam
  double weight_decay = 0.0;    // Adam's L2 term
  int batch_size = 256;         // samples per Step, for callers that draw batches (Step takes any B)
  double grad_clip = 1.0;       // max global gradient norm; <= 0 disables clipping
  // Data parallelism: each Step splits its batch into this many contiguous parts, computes their
  // gradients concurrently (one thread each, on replicas of the net) and sums them in part order,
  // so the numbers depend on `shards` but not on thread timing. The layers are too small for
  // libtorch's intra-op threads to pay (measured slower on 2 cores); whole parts scale.
  int shards = 1;
};

// The field list of BcConfig (core/config_fields.h).
template <class V>
void VisitFields(BcConfig& c, V&& v) {
  v("learning_rate", c.learning_rate, "Adam learning rate");
  v("weight_decay", c.weight_decay, "Adam's L2 term");
  v("batch_size", c.batch_size, "samples per minibatch");
  v("grad_clip", c.grad_clip, "max global gradient norm; <= 0 disables clipping");
  v("shards", c.shards, "minibatch parts computed on parallel threads, summed in order");
}

// How an actor turns logits into an action.
struct ActConfig {
  double temperature = 1.0;  // softmax temperature (> 0)
  double epsilon = 0.1;      // probability of a uniform cell instead of a policy sample
  bool greedy = false;       // argmax, ignoring temperature and epsilon (evaluation)
};

// The field list of ActConfig (core/config_fields.h).
template <class V>
void VisitFields(ActConfig& c, V&& v) {
  v("temperature", c.temperature, "softmax temperature (> 0)");
  v("epsilon", c.epsilon, "probability of a uniform cell instead of a policy sample");
  v("greedy", c.greedy, "argmax, ignoring temperature and epsilon (evaluation)");
}

}  // namespace lcagent::policy

// A probe of what BC can learn from a run's own buffer: a fresh policy trained on part of the
// buffer's samples and tested on the rest, where the test scenes have the named object at
// positions no training scene has it (a checkerboard of squares over its xy: train on one colour,
// test on the other). The figure is how often the greedy pick lands on that object in states where
// nothing is held. It separates the data from the head (docs/paper-regime.md): the same states with
// the buffer's labels, with the object's centre as the label, or with the centre plus a random
// offset like a real grasp's, and with or without the scene's symmetries (policy/scene_symmetry.h).
#pragma once

#include <cstdint>
#include <functional>
#include <string>

#include "core/color.h"
#include "policy/policy_config.h"
#include "policy/scene_symmetry.h"

namespace lcagent::agent {

// What the probe trains on, in --help order: the buffer's own cells; the object's centre cell;
// the centre plus a uniform offset within grasp_radius, drawn once per sample (states with
// something held keep the buffer's labels in all three).
inline constexpr const char* kBcProbeLabels[] = {"buffer", "centre", "spread"};

struct BcProbeConfig {
  std::string labels = "buffer";
  Color object = Color::kRed;      // the object the probe's picks are judged against
  policy::PolicyConfig policy;     // the fresh policy (head, width, ...)
  policy::BcConfig bc;             // its BC (the agent's defaults by default: Adam 3e-3, 2 shards)
  policy::SceneAugment augment;    // applied to every minibatch, as --bc-symmetry / --bc-shift do
  int steps = 1600;                // BC steps of bc.batch_size samples, drawn by the buffer's weights
  uint64_t seed = 0;               // policy init, minibatches, augmentation, spread offsets
  double square = 0.03;            // side (m) of the checkerboard's squares
  double grasp_radius = 0.045;     // a greedy pick within this of the object's centre counts as on it
};

struct BcProbeResult {
  int64_t samples = 0, train_samples = 0, test_samples = 0;  // test: the test half's nothing-held states
  double label_on_object = 0;   // weighted share of the training labels (nothing held) within grasp_radius
  double train_on_object = 0;   // greedy picks on the object, training states with nothing held
  double test_on_object = 0;    // ... test states with nothing held (unseen positions)
  double loss = 0;              // the last BC step's loss
};

// Runs the probe on the task buffer at `buffer_path` (RUN/checkpoints/round_*/buffer.safetensors).
// `progress(step, result so far)` is called at each quarter of the steps. Throws lcagent::Error for
// an unreadable buffer, an unknown label kind, a split that leaves either half without samples of
// the kind it needs, or a config the policy refuses.
BcProbeResult RunBcProbe(const std::string& buffer_path, const BcProbeConfig& config,
                         const std::function<void(int, const BcProbeResult&)>& progress = {});

}  // namespace lcagent::agent

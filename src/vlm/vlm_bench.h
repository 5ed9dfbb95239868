// Speed figures of the VLM (what `lcagent bench vlm` prints): image embedding throughput at batch
// 1 and a large batch, and training throughput. Timing lives here so the CLI stays torch-free.
#pragma once

#include <cstdint>
#include <string>

#include "vlm/clip_config.h"

namespace lcagent::vlm {

// What to measure.
struct VlmBenchConfig {
  ClipConfig model;            // architecture (default: the from-scratch default); ignored with model_dir
  std::string model_dir;       // when set, bench this trained model directory instead
  double seconds = 2.0;        // wall time per measurement (at least one call each)
  int large_batch = 256;       // images per call for the batched figure
  int train_batch = 32;        // images per training step
  int threads = 0;             // torch intra-op threads; 0 keeps libtorch's default
  uint64_t seed = 0;           // random weights and inputs
};

// Measured figures.
struct VlmBenchResult {
  int threads = 0;                    // torch intra-op threads used
  int64_t parameters = 0;             // model parameter count
  double images_per_s_batch1 = 0;     // Detector::Embed, one observation (all views) per call
  double images_per_s_large = 0;      // Detector::Embed, large_batch observations per call
  double train_samples_per_s = 0;     // forward + backward + Adam, train_batch observations per step
  double text_embeds_per_s = 0;       // the 9 captions embedded per call, counted per caption
};

// Runs the measurements on random inputs (weights random unless model_dir is given).
VlmBenchResult RunVlmBench(const VlmBenchConfig& config);

}  // namespace lcagent::vlm

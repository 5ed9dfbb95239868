// Training and evaluation of the VLM on (views, caption-truth) data: a multi-label objective.
//
// The math. For image i and caption j let c_ij = cos(phi_I(o_i), phi_T(l_j)) in [-1, 1] and
// y_ij in {0, 1} the annotator's truth. The logit is
//     z_ij = s * (c_ij - gamma),   s = exp(logit_scale) (learned, clamped to <= 100),
// i.e. a learned scale s and a bias b = -s * gamma tied to it, and the loss is the mean binary
// cross-entropy  -[w y log sigmoid(z) + (1 - y) log(1 - sigmoid(z))]  over all pairs (w = pos_weight).
// sigmoid(z_ij) > 1/2  <=>  c_ij > gamma, so the classifier the loss trains decides exactly where
// the detector thresholds the cosine: the learned scale only sharpens the boundary, it cannot
// move it (a free bias would put it at -b/s and make gamma meaningless). Every true caption of
// an image is a positive; every other caption a negative; no softmax over captions.
//
// Auxiliary state loss (state_loss_weight > 0, off by default): a linear head on the image
// embedding (before normalisation) regresses the simulator state the render came from (the
// dataset's /states: object and tool positions, the held object), standardised per column over
// the training split, and w * MSE is added to the loss. It asks the image tower to locate every
// object, which is what "X on top of Y" turns on; the head is dropped after training (the model
// stays a plain CLIP). Mirrored samples are left out of it (a mirror moves the positions).
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "vlm/clip_model.h"
#include "vlm/detection_metrics.h"
#include "vlm/tokenizer.h"
#include "vlm/vlm_dataset.h"

namespace lcagent::vlm {

// Hyper-parameters of TrainVlm.
struct TrainConfig {
  int epochs = 40;                 // passes over the training split (1,000 renders: still improving at 40)
  int batch_size = 32;             // images per step (each scored against every caption)
  double learning_rate = 2e-3;     // Adam, after a linear warm-up, cosine-decayed to 10%
  double warmup_fraction = 0.05;   // share of steps with linear warm-up
  double weight_decay = 0.0;       // Adam's L2 term
  double pos_weight = 1.0;         // weight of positive pairs in the loss
  double holdout_fraction = 0.1;   // share held out when no eval set is given
  int shift_pixels = 4;            // augmentation: shift each training view by up to this many pixels (edges replicated);
                                   // camera jitter that raised held-out precision and recall over no shift (README)
  bool mirror = false;             // augmentation: mirror a training sample's views left-right with probability 1/2
                                   // (every caption is about grasping or stacking, which a mirror keeps)
  double state_loss_weight = 0.0;  // weight of the auxiliary state loss (above; needs /states); 0: off
  double gamma = 0.8;              // decision threshold on the cosine (also the loss's boundary)
  uint64_t seed = 0;               // shuffling and the split; same seed and data -> same model
  int eval_batch_size = 32;        // images per evaluation forward (CPU: fastest per image near 32)
  int eval_every = 1;              // evaluate after every k-th epoch (and the last); history holds those
  bool progress = true;            // progress line on stderr
  std::string checkpoint_dir;      // write checkpoint.safetensors here after every checkpoint_every-th epoch and
                                   // the last one run (see TrainVlm); empty: no checkpoints
  int checkpoint_every = 1;        // epochs between checkpoints
  std::string resume_from;         // continue from this checkpoint (the file or its directory); empty: start fresh
  int stop_after_epoch = 0;        // end this call after that epoch (evaluated, checkpointed); 0: run all epochs
};

// One line of the training history.
struct EpochStats {
  int epoch = 0;
  double train_loss = 0.0;       // mean over the epoch's steps (the caption loss)
  double train_state_loss = 0.0; // mean auxiliary state MSE over the epoch's steps (0 when off)
  DetectionMetrics heldout;      // after the epoch
  double logit_scale_exp = 0.0;  // s
};

// What TrainVlm returns.
struct TrainResult {
  std::vector<EpochStats> history;
  DetectionMetrics heldout;     // final held-out metrics
  int64_t train_samples = 0;    // size of the training split
  int64_t heldout_samples = 0;  // size of the held-out split
  double samples_per_second = 0.0;  // training throughput (images per second, excluding evaluation)
  int epochs_done = 0;              // last epoch trained (config.epochs unless stopped early)
  int resumed_from_epoch = 0;       // epoch of the checkpoint this run continued from; 0: started fresh
};

// File name of a training checkpoint inside TrainConfig::checkpoint_dir.
inline constexpr const char* kCheckpointFile = "checkpoint.safetensors";

// The caption texts of a dataset as token rows [C, context_length] for the model.
torch::Tensor CaptionTokens(const Tokenizer& tokenizer, const std::vector<std::string>& captions, int context_length);

// The objective above for a batch: cosines [B, C], labels [B, C] (0/1), learned logit_scale.
torch::Tensor MultiLabelLoss(const torch::Tensor& cosines, const torch::Tensor& labels, const torch::Tensor& logit_scale,
                             double gamma, double pos_weight);

// Shifts every view of uint8 images [B, V, H, W, 3] by a random offset in [-max_shift, max_shift]
// per axis, replicating edge pixels (camera jitter; captions are invariant to it).
torch::Tensor RandomShift(const torch::Tensor& images, int max_shift, torch::Generator& generator);

// Mirrors all views of each sample of uint8 images [B, V, H, W, 3] left-right with probability
// 1/2 (one draw per sample, so the views stay one consistent, mirrored scene). `flipped`, when
// given, receives which samples were mirrored (bool [B]).
torch::Tensor RandomMirror(const torch::Tensor& images, torch::Generator& generator, torch::Tensor* flipped = nullptr);

// The learning rate at optimiser step `step` (0-based) of `total_steps`: a linear warm-up to `base`
// over the first max(1, round(warmup_fraction * total_steps)) steps, then a cosine decay that
// reaches 10% of `base` at the last step.
double ScheduledLearningRate(double base, double warmup_fraction, int64_t step, int64_t total_steps);

// Cosine matrix [B, C] of images (uint8 [B, V, H, W, 3]) against caption tokens [C, L].
torch::Tensor CosineScores(ClipModel& model, const torch::Tensor& images, const torch::Tensor& caption_tokens);

// Evaluates (eval mode, no grad) detection at `gamma` on every sample of `data`.
DetectionMetrics EvaluateVlm(ClipModel& model, const Tokenizer& tokenizer, const VlmDataset& data, double gamma,
                             int batch_size = 32);

// Trains `model` on `train`; measures on `eval` when given, else on a seeded held-out split of
// `train`. Deterministic for a given seed, data and thread count. Throws lcagent::Error on an
// empty or inconsistent dataset, captions the tokenizer cannot encode, or a non-finite loss.
//
// Checkpoints (config.checkpoint_dir/checkpoint.safetensors, written to a temporary file and
// renamed, so a kill leaves the previous one) hold everything the rest of the run depends on:
//   model/<name>        the weights (OpenAI state-dict names)
//   adam/<name>/...     Adam's step, exp_avg, exp_avg_sq per parameter (nn/optim_state.h)
//   state_head/..., state_adam/...  the auxiliary state head and its Adam state (when on)
//   rng/augment         the augmentation generator's state (shift, mirror)
//   order/permutation   the sample order (each epoch reshuffles the previous epoch's order)
//   metadata            format, epoch, step, samples, train_seconds, history (JSON), the training
//                       settings and data sizes that must match on resume (JSON), the model config
// The epoch shuffles are drawn from DeriveSeed(seed, epoch) and the learning rate is a function of
// the step, so neither needs more state. Resuming (config.resume_from) checks the settings, data
// sizes and model config against the checkpoint (an error names what differs), restores all of
// the above into `model` and the optimiser, and continues after the checkpoint's epoch: N epochs
// in one call and N/2 + resume + N/2 give the same weights (same thread count).
TrainResult TrainVlm(ClipModel& model, const Tokenizer& tokenizer, const VlmDataset& train, const VlmDataset* eval,
                     const TrainConfig& config);

}  // namespace lcagent::vlm

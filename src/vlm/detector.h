// The VLM as the agent sees it: embeddings, cosine scores and caption detection at gamma.
//
// A model directory holds exactly:
//   model.safetensors   the ClipModel weights under OpenAI CLIP state-dict names
//   config.json         ClipConfigToJson (architecture, views, pooling, gamma, tokenizer kind/file)
//   <tokenizer file>    vocab.txt (word tokenizer) or bpe_simple_vocab_16e6.txt.gz (CLIP BPE)
//
// Thread safety: a Detector is an immutable snapshot. The model is put in eval mode when the
// Detector is built and never changed afterwards; every method is const, runs under
// torch::NoGradGuard (no autograd state), keeps no caches, and the tokenizer is immutable. So any
// number of threads may call Embed/Scores/Detect on one Detector at once. To publish new weights,
// build a new Detector and swap a std::shared_ptr<const Detector> (readers keep the old one
// alive while they use it). Training must use its own ClipModel, not a Detector's.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include <torch/types.h>

#include "vlm/clip_model.h"
#include "vlm/tokenizer.h"

namespace lcagent::vlm {

// Saves a model directory (creating it); throws lcagent::Error naming the path on failure.
void SaveModelDir(const std::string& dir, ClipModel& model, const Tokenizer& tokenizer);

// A model directory's contents.
struct LoadedModel {
  ClipModel model{nullptr};
  std::shared_ptr<const Tokenizer> tokenizer;
};

// Loads a model directory (see the file comment); `tokenizer_path`, when given, replaces the
// directory's tokenizer file. Throws lcagent::Error naming the directory and the mismatch
// (missing file, config vs weights, vocabulary size, end-token id).
LoadedModel LoadModelDir(const std::string& dir, const std::string& tokenizer_path = "");

// Batched, no-grad, thread-safe access to a trained dual encoder.
class Detector {
 public:
  // LoadModelDir wrapped in a Detector (e.g. OpenAI CLIP weights + a user-supplied merges file).
  static Detector Load(const std::string& dir, const std::string& tokenizer_path = "");

  // Wraps a model (switched to eval mode; do not train it afterwards) and its tokenizer. Inputs of
  // any batch size are encoded in chunks of `chunk` observations, which bounds activation memory
  // (attention scores grow with the batch); the chunk size barely changes the rate, since
  // streaming the views through memory dominates (README, "The VLM", measured).
  Detector(ClipModel model, std::shared_ptr<const Tokenizer> tokenizer, int chunk = 32);

  // Image embeddings [B, embed_dim], L2-normalised, of uint8 views [B, V, H, W, 3].
  torch::Tensor Embed(const torch::Tensor& images) const;
  // Text embeddings [T, embed_dim], L2-normalised; throws on text the tokenizer cannot encode.
  torch::Tensor Embed(const std::vector<std::string>& texts) const;
  // Cosine similarities [B, T] of images and texts.
  torch::Tensor Scores(const torch::Tensor& images, const std::vector<std::string>& texts) const;
  // Cosines [B, T] of precomputed (normalised) embeddings, e.g. cached image embeddings.
  static torch::Tensor Scores(const torch::Tensor& image_embeddings, const torch::Tensor& text_embeddings);
  // Bool [B, T]: Scores(images, texts) > gamma; gamma < -1 (the default) means the config's.
  torch::Tensor Detect(const torch::Tensor& images, const std::vector<std::string>& texts, double gamma = -2.0) const;

  // The configured threshold (0.8 by default).
  double gamma() const { return model_->config.gamma; }
  // Architecture and settings.
  const ClipConfig& config() const { return model_->config; }
  // The tokenizer.
  const Tokenizer& tokenizer() const { return *tokenizer_; }
  // Saves the snapshot as a model directory.
  void Save(const std::string& dir) const;

 private:
  ClipModel model_;  // forward is free of side effects; called through ptr() from const methods
  std::shared_ptr<const Tokenizer> tokenizer_;
  int chunk_;
};

}  // namespace lcagent::vlm

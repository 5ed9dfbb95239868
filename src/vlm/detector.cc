#include "vlm/detector.h"

#include <filesystem>
#include <fstream>

#include <nlohmann/json.hpp>
#include <torch/torch.h>

#include "core/error.h"
#include "core/files.h"
#include "nn/state_dict_loader.h"
#include "vlm/shipped_vlms.h"

namespace lcagent::vlm {
namespace {

torch::Tensor Normalize(const torch::Tensor& x) {
  return torch::nn::functional::normalize(x, torch::nn::functional::NormalizeFuncOptions().dim(-1));
}

}  // namespace

void SaveModelDir(const std::string& dir, ClipModel& model, const Tokenizer& tokenizer) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw Error("VLM model directory '" + dir + "': cannot create: " + ec.message());
  ClipConfig c = model->config;
  c.tokenizer = tokenizer.Kind();
  c.tokenizer_file = tokenizer.FileName();
  if (c.vocab_size != tokenizer.VocabSize()) {
    throw Error("VLM model directory '" + dir + "': the model has " + std::to_string(c.vocab_size) +
                " token embeddings but the tokenizer " + std::to_string(tokenizer.VocabSize()) + " ids");
  }
  SaveStateDict(*model, dir + "/model.safetensors", {{"format", "lcagent-vlm"}});
  WriteTextFile(dir + "/config.json", ClipConfigToJson(c).dump(1) + "\n");  // checks the write, not only the open
  tokenizer.Save(dir);
}

LoadedModel LoadModelDir(const std::string& given, const std::string& tokenizer_path) {
  const std::string dir = ResolveVlmDir(given);
  const std::string pre = "VLM model directory '" + dir + "': ";
  std::ifstream in(dir + "/config.json");
  if (!in) throw Error(pre + "no config.json (train one with `lcagent vlm-train` or point at a model directory)");
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception& e) {
    throw Error(pre + "config.json is not valid JSON: " + e.what());
  }
  const ClipConfig c = ClipConfigFromJson(j, dir + "/config.json");
  const std::string tok_path = tokenizer_path.empty() ? dir + "/" + c.tokenizer_file : tokenizer_path;
  std::shared_ptr<const Tokenizer> tok = LoadTokenizer(c.tokenizer, tok_path);
  if (tok->VocabSize() != c.vocab_size) {
    throw Error(pre + "config.json says vocab_size " + std::to_string(c.vocab_size) + " but the tokenizer '" + tok_path +
                "' has " + std::to_string(tok->VocabSize()) + " ids (files from different models?)");
  }
  if (c.pooling == "eot" && tok->EotId() != c.eot_id) {
    throw Error(pre + "config.json pools at eot_id " + std::to_string(c.eot_id) + " but the tokenizer's is " +
                std::to_string(tok->EotId()));
  }
  ClipModel model(c);
  LoadStateDictFile(*model, dir + "/model.safetensors");
  return {model, tok};
}

Detector Detector::Load(const std::string& dir, const std::string& tokenizer_path) {
  LoadedModel m = LoadModelDir(dir, tokenizer_path);
  return Detector(m.model, m.tokenizer);
}

Detector::Detector(ClipModel model, std::shared_ptr<const Tokenizer> tokenizer, int chunk)
    : model_(std::move(model)), tokenizer_(std::move(tokenizer)), chunk_(std::max(1, chunk)) {
  if (!tokenizer_) throw Error("Detector: no tokenizer");
  model_->eval();
}

torch::Tensor Detector::Embed(const torch::Tensor& images) const {
  torch::NoGradGuard no_grad;
  const int64_t n = images.dim() > 0 ? images.size(0) : 0;
  std::vector<torch::Tensor> parts;
  for (int64_t b = 0; b < n; b += chunk_) {
    const torch::Tensor x = PreprocessImages(images.slice(0, b, std::min(n, b + chunk_)), model_->config);
    parts.push_back(Normalize(model_.ptr()->EncodeImage(x)));
  }
  if (parts.empty()) {
    PreprocessImages(images, model_->config);  // throws on a wrong layout; else an empty batch
    return torch::empty({0, model_->config.embed_dim});
  }
  return parts.size() == 1 ? parts[0] : torch::cat(parts, 0);
}

torch::Tensor Detector::Embed(const std::vector<std::string>& texts) const {
  torch::NoGradGuard no_grad;
  const int l = model_->config.context_length;
  std::vector<int64_t> flat;
  flat.reserve(texts.size() * static_cast<std::size_t>(l));
  for (const std::string& t : texts) {
    const std::vector<int64_t> row = tokenizer_->EncodeRow(t, l, model_->config.tokenizer == "clip_bpe");
    flat.insert(flat.end(), row.begin(), row.end());
  }
  if (texts.empty()) return torch::empty({0, model_->config.embed_dim});
  return Normalize(model_.ptr()->EncodeText(torch::tensor(flat, torch::kInt64).view({static_cast<int64_t>(texts.size()), l})));
}

torch::Tensor Detector::Scores(const torch::Tensor& image_embeddings, const torch::Tensor& text_embeddings) {
  return torch::matmul(image_embeddings, text_embeddings.t());
}

torch::Tensor Detector::Scores(const torch::Tensor& images, const std::vector<std::string>& texts) const {
  torch::NoGradGuard no_grad;
  return Scores(Embed(images), Embed(texts));
}

torch::Tensor Detector::Detect(const torch::Tensor& images, const std::vector<std::string>& texts, double gamma) const {
  return Scores(images, texts).gt(gamma < -1.0 ? model_->config.gamma : gamma);
}

void Detector::Save(const std::string& dir) const {
  ClipModel m = model_;
  SaveModelDir(dir, m, *tokenizer_);
}

}  // namespace lcagent::vlm

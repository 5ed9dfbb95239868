#include "vlm/trainer.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <numeric>
#include <random>

#include <fmt/format.h>
#include <nlohmann/json.hpp>
#include <ATen/CPUGeneratorImpl.h>
#include <torch/torch.h>

#include "core/error.h"
#include "core/files.h"
#include "core/progress.h"
#include "core/rng.h"
#include "nn/optim_state.h"
#include "nn/state_dict_loader.h"
#include "nn/tensor_file.h"

namespace lcagent::vlm {
namespace {

constexpr double kMaxLogitScale = 4.6052;  // log(100), OpenAI's clamp

torch::Tensor Normalize(const torch::Tensor& x) {
  return torch::nn::functional::normalize(x, torch::nn::functional::NormalizeFuncOptions().dim(-1));
}

void CheckCompatible(const ClipModel& model, const VlmDataset& data, const std::string& what) {
  data.Validate(what);
  const ClipConfig& c = model->config;
  if (data.images.size(1) != c.num_views || data.images.size(2) != c.image_resolution ||
      data.images.size(3) != c.image_resolution) {
    throw Error("VLM training: " + what + " has views [" + std::to_string(data.images.size(1)) + " x " +
                std::to_string(data.images.size(2)) + " x " + std::to_string(data.images.size(3)) +
                "] but the model expects " + std::to_string(c.num_views) + " x " + std::to_string(c.image_resolution) +
                " x " + std::to_string(c.image_resolution));
  }
}

std::string MetricsText(const DetectionMetrics& m) {
  return fmt::format("P {:.4f} R {:.4f} loss {:.4f}", m.Precision(), m.Recall(), m.loss);
}

// ---- checkpoints (format in trainer.h) ----

constexpr const char* kCheckpointFormat = "lcagent-vlm-checkpoint";

nlohmann::json MetricsToJson(const DetectionMetrics& m) {
  return {{"tp", m.tp}, {"fp", m.fp}, {"fn", m.fn}, {"tn", m.tn}, {"loss", m.loss}, {"per_caption", m.per_caption}};
}

DetectionMetrics MetricsFromJson(const nlohmann::json& j) {
  DetectionMetrics m;
  m.tp = j.at("tp"), m.fp = j.at("fp"), m.fn = j.at("fn"), m.tn = j.at("tn"), m.loss = j.at("loss");
  m.per_caption = j.at("per_caption").get<std::vector<std::array<int64_t, 4>>>();
  return m;
}

// The settings and data that the rest of a run depends on; a resumed run must match all of them.
nlohmann::json RunFingerprint(const TrainConfig& c, const VlmDataset& train, const VlmDataset& heldout, bool eval_given) {
  return {{"epochs", c.epochs},
          {"batch_size", c.batch_size},
          {"learning_rate", c.learning_rate},
          {"warmup_fraction", c.warmup_fraction},
          {"weight_decay", c.weight_decay},
          {"pos_weight", c.pos_weight},
          {"holdout_fraction", eval_given ? 0.0 : c.holdout_fraction},
          {"shift_pixels", c.shift_pixels},
          {"mirror", c.mirror},
          {"state_loss_weight", c.state_loss_weight},
          {"gamma", c.gamma},
          {"seed", c.seed},
          {"eval_set_given", eval_given},
          {"train_samples", train.size()},
          {"train_positives", train.labels.sum().item<int64_t>()},
          {"heldout_samples", heldout.size()},
          {"heldout_positives", heldout.labels.sum().item<int64_t>()}};
}

// "key: a (checkpoint) vs b (this run)" for every key that differs.
std::string Differences(const nlohmann::json& saved, const nlohmann::json& now) {
  std::string out;
  for (auto it = now.begin(); it != now.end(); ++it) {
    const nlohmann::json s = saved.contains(it.key()) ? saved.at(it.key()) : nlohmann::json();
    if (s != it.value()) out += (out.empty() ? "" : "; ") + it.key() + " " + s.dump() + " (checkpoint) vs " + it.value().dump() + " (this run)";
  }
  return out;
}

// The training state besides the model and the optimiser.
struct RunState {
  int epoch = 0;
  int64_t step = 0, samples = 0;
  double train_seconds = 0.0;
  std::vector<EpochStats> history;
};

// The auxiliary state head and its optimiser (trainer.h); absent (null) when the state loss is off.
struct StateHead {
  torch::nn::Linear head{nullptr};
  std::unique_ptr<torch::optim::Adam> opt;
  torch::Tensor mean, scale;  // per-column standardisation of the targets over the training split
};

void SaveCheckpoint(const std::string& dir, ClipModel& model, const torch::optim::Adam& opt, const StateHead& aux,
                    const torch::Generator& augment, const std::vector<int64_t>& perm, const RunState& state,
                    const nlohmann::json& fingerprint) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw Error("VLM training: cannot create checkpoint directory '" + dir + "': " + ec.message());
  NamedTensors tensors = NamedStateTensors(*model, [](const std::string& n) { return "model/" + n; });
  AppendAdamState(opt, *model, "adam/", tensors);
  if (aux.head) {
    for (auto& t : NamedStateTensors(*aux.head, [](const std::string& n) { return "state_head/" + n; })) tensors.push_back(t);
    AppendAdamState(*aux.opt, *aux.head, "state_adam/", tensors);
  }
  tensors.emplace_back("rng/augment", GeneratorState(augment));
  tensors.emplace_back("order/permutation", torch::tensor(perm, torch::kInt64));
  nlohmann::json history = nlohmann::json::array();
  for (const EpochStats& e : state.history) {
    history.push_back({{"epoch", e.epoch}, {"train_loss", e.train_loss}, {"train_state_loss", e.train_state_loss},
                       {"logit_scale_exp", e.logit_scale_exp}, {"heldout", MetricsToJson(e.heldout)}});
  }
  const nlohmann::json counters = {{"epoch", state.epoch}, {"step", state.step}, {"samples", state.samples},
                                   {"train_seconds", state.train_seconds}};
  ReplaceFile(dir + "/" + kCheckpointFile, [&](const std::string& tmp) {
    SaveTensorFile(tmp, tensors,
                   {{"format", kCheckpointFormat},
                    {"counters", counters.dump()},
                    {"history", history.dump()},
                    {"run", fingerprint.dump()},
                    {"model_config", ClipConfigToJson(model->config).dump()}});
  });
}

RunState LoadCheckpoint(const std::string& where, ClipModel& model, torch::optim::Adam& opt, StateHead& aux,
                        torch::Generator& augment, std::vector<int64_t>& perm, const nlohmann::json& fingerprint) {
  std::error_code ec;
  const std::string path = std::filesystem::is_directory(where, ec) ? where + "/" + kCheckpointFile : where;
  const std::string pre = "VLM training: checkpoint '" + path + "': ";
  if (!std::filesystem::is_regular_file(path, ec)) throw Error(pre + "not found (resume from a directory that training wrote with checkpoints on)");
  std::map<std::string, std::string> meta;
  const TensorMap tensors = LoadTensorFile(path, &meta);
  if (meta["format"] != kCheckpointFormat) throw Error(pre + "not a VLM training checkpoint (format '" + meta["format"] + "')");
  RunState state;
  try {
    const nlohmann::json model_config = nlohmann::json::parse(meta.at("model_config"));
    const std::string model_diff = Differences(model_config, ClipConfigToJson(model->config));
    if (!model_diff.empty()) throw Error(pre + "written for a different model: " + model_diff);
    nlohmann::json saved_run = nlohmann::json::parse(meta.at("run"));
    // Settings added after the first checkpoints, with the value those older runs trained with.
    const nlohmann::json added_later = {{"mirror", false}, {"state_loss_weight", 0.0}};
    for (auto it = added_later.begin(); saved_run.is_object() && it != added_later.end(); ++it) {
      if (!saved_run.contains(it.key())) saved_run[it.key()] = it.value();
    }
    const std::string run_diff = Differences(saved_run, fingerprint);
    if (!run_diff.empty()) throw Error(pre + "written by a run with other settings or data: " + run_diff);
    const nlohmann::json counters = nlohmann::json::parse(meta.at("counters"));
    state.epoch = counters.at("epoch"), state.step = counters.at("step"), state.samples = counters.at("samples");
    state.train_seconds = counters.at("train_seconds");
    for (const nlohmann::json& e : nlohmann::json::parse(meta.at("history"))) {
      EpochStats s;
      s.epoch = e.at("epoch"), s.train_loss = e.at("train_loss"), s.logit_scale_exp = e.at("logit_scale_exp");
      s.train_state_loss = e.value("train_state_loss", 0.0);
      s.heldout = MetricsFromJson(e.at("heldout"));
      state.history.push_back(s);
    }
  } catch (const std::out_of_range& e) {
    throw Error(pre + "incomplete metadata (" + e.what() + ")");
  } catch (const nlohmann::json::exception& e) {
    throw Error(pre + "bad metadata: " + e.what());
  }
  for (const char* name : {"rng/augment", "order/permutation"}) {
    if (!tensors.count(name)) throw Error(pre + "no tensor '" + name + "'");
  }
  const torch::Tensor order = tensors.at("order/permutation");
  if (order.scalar_type() != torch::kInt64 || order.dim() != 1 || order.size(0) != static_cast<int64_t>(perm.size()) ||
      (order.numel() > 0 && (order.min().item<int64_t>() < 0 || order.max().item<int64_t>() >= order.numel()))) {
    throw Error(pre + "'order/permutation' is not a permutation of the " + std::to_string(perm.size()) + " training samples");
  }
  LoadStateDict(*model, WithPrefix(tensors, "model/"), path);
  RestoreAdamState(opt, *model, tensors, "adam/", path);
  if (aux.head) {
    LoadStateDict(*aux.head, WithPrefix(tensors, "state_head/"), path);
    RestoreAdamState(*aux.opt, *aux.head, tensors, "state_adam/", path);
  }
  RestoreGeneratorState(augment, tensors.at("rng/augment"), path);
  std::copy(order.data_ptr<int64_t>(), order.data_ptr<int64_t>() + order.numel(), perm.begin());
  return state;
}

}  // namespace

torch::Tensor CaptionTokens(const Tokenizer& tokenizer, const std::vector<std::string>& captions, int context_length) {
  std::vector<int64_t> flat;
  for (const std::string& c : captions) {
    const std::vector<int64_t> row = tokenizer.EncodeRow(c, context_length);
    flat.insert(flat.end(), row.begin(), row.end());
  }
  return torch::tensor(flat, torch::kInt64).view({static_cast<int64_t>(captions.size()), context_length});
}

torch::Tensor MultiLabelLoss(const torch::Tensor& cosines, const torch::Tensor& labels, const torch::Tensor& logit_scale,
                             double gamma, double pos_weight) {
  const torch::Tensor s = logit_scale.clamp_max(kMaxLogitScale).exp();
  const torch::Tensor z = s * (cosines - gamma);
  const torch::Tensor y = labels.to(torch::kFloat32);
  auto opts = torch::nn::functional::BinaryCrossEntropyWithLogitsFuncOptions();
  if (pos_weight != 1.0) opts = opts.pos_weight(torch::full({cosines.size(1)}, pos_weight));
  return torch::nn::functional::binary_cross_entropy_with_logits(z, y, opts);
}

torch::Tensor RandomShift(const torch::Tensor& images, int max_shift, torch::Generator& generator) {
  if (max_shift <= 0) return images;
  const int64_t b = images.size(0), v = images.size(1), h = images.size(2), w = images.size(3);
  const torch::Tensor offsets = torch::randint(-max_shift, max_shift + 1, {b, v, 2}, generator, torch::kInt64);
  const auto acc = offsets.accessor<int64_t, 3>();
  const torch::Tensor rows = torch::arange(h, torch::kInt64), cols = torch::arange(w, torch::kInt64);
  torch::Tensor out = torch::empty_like(images);
  for (int64_t i = 0; i < b; ++i) {
    for (int64_t k = 0; k < v; ++k) {
      const torch::Tensor r = (rows - acc[i][k][0]).clamp(0, h - 1), c = (cols - acc[i][k][1]).clamp(0, w - 1);
      out[i][k].copy_(images[i][k].index_select(0, r).index_select(1, c));
    }
  }
  return out;
}

torch::Tensor RandomMirror(const torch::Tensor& images, torch::Generator& generator, torch::Tensor* flipped) {
  const torch::Tensor flip = torch::randint(0, 2, {images.size(0)}, generator, torch::kInt64).to(torch::kBool);
  if (flipped) *flipped = flip;
  return torch::where(flip.view({-1, 1, 1, 1, 1}), images.flip({3}), images);
}

namespace {

// The cosine matrix [B, C] of image embeddings [B, D] (EncodeImage, not normalised) against caption tokens.
torch::Tensor CosinesOfImageFeatures(ClipModel& model, const torch::Tensor& image_features,
                                     const torch::Tensor& caption_tokens) {
  return torch::matmul(Normalize(image_features), Normalize(model->EncodeText(caption_tokens)).t());
}

}  // namespace

torch::Tensor CosineScores(ClipModel& model, const torch::Tensor& images, const torch::Tensor& caption_tokens) {
  return CosinesOfImageFeatures(model, model->EncodeImage(PreprocessImages(images, model->config)), caption_tokens);
}

DetectionMetrics EvaluateVlm(ClipModel& model, const Tokenizer& tokenizer, const VlmDataset& data, double gamma,
                             int batch_size) {
  CheckCompatible(model, data, "evaluation data");
  const bool was_training = model->is_training();
  model->eval();
  torch::NoGradGuard no_grad;
  const torch::Tensor tokens = CaptionTokens(tokenizer, data.captions, model->config.context_length);
  const int64_t n = data.size(), c = static_cast<int64_t>(data.captions.size());
  DetectionMetrics m;
  m.per_caption.assign(static_cast<std::size_t>(c), {0, 0, 0, 0});
  double loss_sum = 0.0;
  const torch::Tensor txt = Normalize(model->EncodeText(tokens));
  for (int64_t b = 0; b < n; b += batch_size) {
    const int64_t e = std::min(n, b + batch_size);
    const torch::Tensor img = Normalize(model->EncodeImage(PreprocessImages(data.images.slice(0, b, e), model->config)));
    const torch::Tensor cos = torch::matmul(img, txt.t());
    const torch::Tensor labels = data.labels.slice(0, b, e);
    loss_sum += MultiLabelLoss(cos, labels, model->logit_scale, gamma, 1.0).item<double>() * double(e - b);
    const torch::Tensor pred = cos.gt(gamma), truth = labels.to(torch::kBool);
    const torch::Tensor tp = (pred & truth).sum(0), fp = (pred & ~truth).sum(0), fn = (~pred & truth).sum(0),
                        tn = (~pred & ~truth).sum(0);
    for (int64_t j = 0; j < c; ++j) {
      auto& row = m.per_caption[static_cast<std::size_t>(j)];
      row[0] += tp[j].item<int64_t>(), row[1] += fp[j].item<int64_t>();
      row[2] += fn[j].item<int64_t>(), row[3] += tn[j].item<int64_t>();
    }
  }
  for (const auto& row : m.per_caption) m.tp += row[0], m.fp += row[1], m.fn += row[2], m.tn += row[3];
  m.loss = loss_sum / double(n);
  if (was_training) model->train();
  return m;
}

double ScheduledLearningRate(double base, double warmup_fraction, int64_t step, int64_t total_steps) {
  const int64_t warmup = std::max<int64_t>(1, std::llround(warmup_fraction * double(total_steps)));
  const double progress_frac = double(step) / double(std::max<int64_t>(1, total_steps - 1));
  return step < warmup ? base * double(step + 1) / double(warmup)
                       : base * (0.1 + 0.9 * 0.5 * (1 + std::cos(M_PI * progress_frac)));
}

namespace {

// The training and held-out splits: `eval` when given, else a seeded share of `train`.
struct Splits {
  VlmDataset train, heldout;
};

Splits SplitData(const ClipModel& model, const VlmDataset& train, const VlmDataset* eval, const TrainConfig& cfg) {
  Splits out;
  if (eval) {
    CheckCompatible(model, *eval, "evaluation data");
    if (eval->captions != train.captions) throw Error("VLM training: evaluation and training data have different captions");
    out.train = train;
    out.heldout = *eval;
    return out;
  }
  if (train.size() < 2) throw Error("VLM training: need at least 2 samples to hold one out");
  std::mt19937_64 rng(DeriveSeed(cfg.seed, 0));
  std::vector<int64_t> order(static_cast<std::size_t>(train.size()));
  std::iota(order.begin(), order.end(), 0);
  std::shuffle(order.begin(), order.end(), rng);
  const int64_t hold = std::clamp<int64_t>(std::llround(cfg.holdout_fraction * double(train.size())), 1, train.size() - 1);
  out.heldout = train.Subset(std::vector<int64_t>(order.begin(), order.begin() + hold));
  out.train = train.Subset(std::vector<int64_t>(order.begin() + hold, order.end()));
  return out;
}

// The auxiliary state head for `split` (trainer.h), or an empty one when the state loss is off.
StateHead MakeStateHead(const ClipModel& model, const VlmDataset& split, const TrainConfig& cfg) {
  StateHead aux;
  if (!(cfg.state_loss_weight >= 0.0)) throw Error("VLM training: the state loss weight must be >= 0");
  if (cfg.state_loss_weight == 0.0) return aux;
  if (!split.has_states()) {
    throw Error("VLM training: the state loss needs the simulator state of every training render (dataset /states), "
                "which this dataset lacks; render it again with `lcagent vlm-data` (files it writes now carry them)");
  }
  if (!torch::isfinite(split.states).all().item<bool>()) {
    throw Error("VLM training: the dataset's /states hold non-finite values (a corrupt file?); render it again "
                "with `lcagent vlm-data`");
  }
  aux.head = torch::nn::Linear(model->config.embed_dim, split.states.size(1));
  aux.opt = std::make_unique<torch::optim::Adam>(
      aux.head->parameters(), torch::optim::AdamOptions(cfg.learning_rate).weight_decay(cfg.weight_decay));
  aux.mean = split.states.mean(0);
  aux.scale = split.states.std(0).clamp_min(1e-3);  // a constant column (nothing ever held) stays finite
  return aux;
}

void SetLearningRate(torch::optim::Adam& opt, double lr) {
  for (auto& group : opt.param_groups()) static_cast<torch::optim::AdamOptions&>(group.options()).lr(lr);
}

// The losses of one training step.
struct StepLosses {
  double caption = 0.0, state = 0.0;
};

// One optimiser step on the samples `batch` of `split` at learning rate `lr`: augmentation, the
// caption loss (plus the state loss when the head is on), backward, Adam, the logit-scale clamp.
// Throws lcagent::Error on a non-finite loss.
StepLosses TrainStep(ClipModel& model, torch::optim::Adam& opt, StateHead& aux, const VlmDataset& split,
                     const std::vector<int64_t>& batch, const torch::Tensor& tokens, torch::Generator& augment,
                     const TrainConfig& cfg, double lr, int epoch) {
  const torch::Tensor idx = torch::tensor(batch, torch::kInt64);
  torch::Tensor images = RandomShift(split.images.index_select(0, idx), cfg.shift_pixels, augment);
  torch::Tensor flipped;
  if (cfg.mirror) images = RandomMirror(images, augment, &flipped);
  const torch::Tensor labels = split.labels.index_select(0, idx);
  SetLearningRate(opt, lr);
  // The image embedding feeds the captions' cosines and the state head alike.
  const torch::Tensor features = model->EncodeImage(PreprocessImages(images, model->config));
  const torch::Tensor caption_loss = MultiLabelLoss(CosinesOfImageFeatures(model, features, tokens), labels,
                                                    model->logit_scale, cfg.gamma, cfg.pos_weight);
  torch::Tensor loss = caption_loss;
  StepLosses out;
  if (aux.head) {
    SetLearningRate(*aux.opt, lr);
    const torch::Tensor target = (split.states.index_select(0, idx) - aux.mean) / aux.scale;
    const torch::Tensor per_sample = (aux.head(features) - target).pow(2).mean(1);
    const torch::Tensor kept = flipped.defined() ? (~flipped).to(torch::kFloat32) : torch::ones_like(per_sample);
    const torch::Tensor state_loss = (per_sample * kept).sum() / kept.sum().clamp_min(1.0);
    out.state = state_loss.item<double>();
    loss = loss + cfg.state_loss_weight * state_loss;
  }
  out.caption = caption_loss.item<double>();
  if (!std::isfinite(out.caption) || !std::isfinite(out.state)) {
    throw Error("VLM training: loss is " + std::to_string(out.caption) +
                (aux.head ? " (state loss " + std::to_string(out.state) + ")" : "") + " at epoch " +
                std::to_string(epoch) + " (lower the learning rate)");
  }
  opt.zero_grad();
  if (aux.head) aux.opt->zero_grad();
  loss.backward();
  opt.step();
  if (aux.head) aux.opt->step();
  {
    torch::NoGradGuard no_grad;
    model->logit_scale.clamp_(0.0, kMaxLogitScale);
  }
  return out;
}

// Whether `epoch` is evaluated: every eval_every-th and the last of the run. A 2,000-render
// held-out set costs more than an epoch on a small training set, hence the choice.
bool EvaluatesAfter(const TrainConfig& cfg, int epoch) {
  return epoch % std::max(1, cfg.eval_every) == 0 || epoch == cfg.epochs;
}

// Whether a checkpoint is written after `epoch`: every checkpoint_every-th and the last of this call.
bool CheckpointsAfter(const TrainConfig& cfg, int epoch, int last) {
  return !cfg.checkpoint_dir.empty() && (epoch % std::max(1, cfg.checkpoint_every) == 0 || epoch == last);
}

}  // namespace

TrainResult TrainVlm(ClipModel& model, const Tokenizer& tokenizer, const VlmDataset& train, const VlmDataset* eval,
                     const TrainConfig& cfg) {
  CheckCompatible(model, train, "training data");
  if (cfg.epochs <= 0 || cfg.batch_size <= 0) throw Error("VLM training: epochs and batch_size must be positive");
  const Splits splits = SplitData(model, train, eval, cfg);
  const VlmDataset& train_split = splits.train;
  const VlmDataset& heldout_split = splits.heldout;
  const torch::Tensor tokens = CaptionTokens(tokenizer, train.captions, model->config.context_length);
  const int64_t n = train_split.size();
  const int64_t steps_per_epoch = (n + cfg.batch_size - 1) / cfg.batch_size;
  const int64_t total_steps = steps_per_epoch * cfg.epochs;

  torch::Generator augment = at::make_generator<at::CPUGeneratorImpl>(DeriveSeed(cfg.seed, 1u << 20));
  torch::optim::Adam opt(model->parameters(), torch::optim::AdamOptions(cfg.learning_rate).weight_decay(cfg.weight_decay));
  StateHead aux = MakeStateHead(model, train_split, cfg);
  TrainResult result;
  result.train_samples = n;
  result.heldout_samples = heldout_split.size();
  ProgressLine progress("vlm-train", cfg.progress);
  std::vector<int64_t> perm(static_cast<std::size_t>(n));
  std::iota(perm.begin(), perm.end(), 0);
  const nlohmann::json fingerprint = RunFingerprint(cfg, train_split, heldout_split, eval != nullptr);
  RunState state;
  if (!cfg.resume_from.empty()) {
    state = LoadCheckpoint(cfg.resume_from, model, opt, aux, augment, perm, fingerprint);
    result.resumed_from_epoch = state.epoch;
    progress.Update(fmt::format("resumed from {} at epoch {}/{}", cfg.resume_from, state.epoch, cfg.epochs), true);
  }
  const int last = cfg.stop_after_epoch > 0 ? std::min(cfg.epochs, cfg.stop_after_epoch) : cfg.epochs;
  std::string last_eval = state.history.empty() ? "held-out: -" : "held-out " + MetricsText(state.history.back().heldout);
  for (int epoch = state.epoch + 1; epoch <= last; ++epoch) {
    model->train();
    std::mt19937_64 epoch_rng(DeriveSeed(cfg.seed, static_cast<uint64_t>(epoch)));
    std::shuffle(perm.begin(), perm.end(), epoch_rng);
    double loss_sum = 0.0, state_loss_sum = 0.0;
    for (int64_t b = 0; b < n; b += cfg.batch_size) {
      const auto t0 = std::chrono::steady_clock::now();
      const int64_t e = std::min(n, b + cfg.batch_size);
      const double lr = ScheduledLearningRate(cfg.learning_rate, cfg.warmup_fraction, state.step, total_steps);
      const StepLosses l = TrainStep(model, opt, aux, train_split, std::vector<int64_t>(perm.begin() + b, perm.begin() + e),
                                     tokens, augment, cfg, lr, epoch);
      state.train_seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      loss_sum += l.caption * double(e - b);
      state_loss_sum += l.state * double(e - b);
      state.samples += e - b;
      ++state.step;
      progress.Update(fmt::format("epoch {}/{} step {}/{} loss {:.4f} | {} | {:.0f} samples/s", epoch, cfg.epochs,
                                  state.step, total_steps, l.caption, last_eval,
                                  double(state.samples) / std::max(state.train_seconds, 1e-9)));
    }
    state.epoch = epoch;
    if (EvaluatesAfter(cfg, epoch)) {
      EpochStats stats;
      stats.epoch = epoch;
      stats.train_loss = loss_sum / double(n);
      stats.train_state_loss = state_loss_sum / double(n);
      stats.heldout = EvaluateVlm(model, tokenizer, heldout_split, cfg.gamma, cfg.eval_batch_size);
      stats.logit_scale_exp = model->logit_scale.exp().item<double>();
      last_eval = "held-out " + MetricsText(stats.heldout);
      state.history.push_back(stats);
      const std::string state_text = aux.head ? fmt::format(" state {:.4f}", stats.train_state_loss) : "";
      progress.Update(fmt::format("epoch {}/{} train loss {:.4f}{} | {}", epoch, cfg.epochs, stats.train_loss, state_text, last_eval),
                      true);
    }
    if (CheckpointsAfter(cfg, epoch, last)) SaveCheckpoint(cfg.checkpoint_dir, model, opt, aux, augment, perm, state, fingerprint);
  }
  result.history = state.history;
  result.epochs_done = state.epoch;
  // The final metrics are those of the weights returned (evaluated now when the last epoch was not).
  if (result.history.empty() || result.history.back().epoch != state.epoch) {
    result.heldout = EvaluateVlm(model, tokenizer, heldout_split, cfg.gamma, cfg.eval_batch_size);
    last_eval = "held-out " + MetricsText(result.heldout);
  } else {
    result.heldout = result.history.back().heldout;
  }
  result.samples_per_second = double(state.samples) / std::max(state.train_seconds, 1e-9);
  progress.Finish(fmt::format("done: {} of {} epochs, {} | {:.0f} samples/s", state.epoch, cfg.epochs, last_eval,
                              result.samples_per_second));
  model->eval();
  return result;
}

}  // namespace lcagent::vlm

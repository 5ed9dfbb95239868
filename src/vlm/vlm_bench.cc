#include "vlm/vlm_bench.h"

#include <torch/torch.h>

#include "core/call_rate.h"
#include "core/caption.h"
#include "vlm/detector.h"
#include "vlm/trainer.h"
#include "vlm/word_tokenizer.h"

namespace lcagent::vlm {
namespace {

// Calls per second of `f` over `seconds` (after one untimed warm-up call).
template <typename F>
double Rate(double seconds, F&& f) {
  return MeasureCallRate(seconds, 1, f).calls_per_s;
}

torch::Tensor RandomViews(int64_t n, const ClipConfig& c) {
  return torch::randint(0, 256, {n, c.num_views, c.image_resolution, c.image_resolution, 3}, torch::kUInt8);
}

}  // namespace

VlmBenchResult RunVlmBench(const VlmBenchConfig& cfg) {
  if (cfg.threads > 0) torch::set_num_threads(cfg.threads);
  torch::manual_seed(static_cast<uint64_t>(cfg.seed));
  const std::vector<std::string> captions = AllCaptionTexts();
  std::shared_ptr<const Tokenizer> tok;
  ClipModel model{nullptr};
  if (!cfg.model_dir.empty()) {
    LoadedModel loaded = LoadModelDir(cfg.model_dir);
    model = loaded.model;
    tok = std::move(loaded.tokenizer);
  } else {
    auto word = std::make_shared<WordTokenizer>(WordTokenizer::FromTexts(captions));
    ClipConfig c = cfg.model;
    c.vocab_size = static_cast<int>(word->VocabSize());
    c.eot_id = word->EotId();
    model = ClipModel(c);
    tok = word;
  }
  VlmBenchResult r;
  r.threads = torch::get_num_threads();
  for (const auto& p : model->parameters()) r.parameters += p.numel();
  const ClipConfig& c = model->config;

  {
    const Detector det(model, tok);
    const torch::Tensor one = RandomViews(1, c), many = RandomViews(cfg.large_batch, c);
    r.images_per_s_batch1 = Rate(cfg.seconds, [&] { det.Embed(one); });
    r.images_per_s_large = cfg.large_batch * Rate(cfg.seconds, [&] { det.Embed(many); });
    r.text_embeds_per_s = double(captions.size()) * Rate(cfg.seconds, [&] { det.Embed(captions); });
  }

  model->train();
  const torch::Tensor tokens = CaptionTokens(*tok, captions, c.context_length);
  const torch::Tensor images = RandomViews(cfg.train_batch, c);
  const torch::Tensor labels = torch::randint(0, 2, {cfg.train_batch, static_cast<int64_t>(captions.size())}, torch::kUInt8);
  torch::optim::Adam opt(model->parameters(), torch::optim::AdamOptions(1e-4));
  r.train_samples_per_s = cfg.train_batch * Rate(cfg.seconds, [&] {
    const torch::Tensor loss = MultiLabelLoss(CosineScores(model, images, tokens), labels, model->logit_scale, c.gamma, 1.0);
    opt.zero_grad();
    loss.backward();
    opt.step();
  });
  model->eval();
  return r;
}

}  // namespace lcagent::vlm

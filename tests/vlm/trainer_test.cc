#include "vlm/trainer.h"

#include <cmath>
#include <filesystem>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <ATen/CPUGeneratorImpl.h>
#include <nlohmann/json.hpp>
#include <torch/torch.h>

#include "core/error.h"
#include "error_of.h"
#include "nn/tensor_file.h"
#include "temp_dir.h"
#include "vlm/synthetic_data.h"
#include "vlm/word_tokenizer.h"

namespace lcagent::vlm {
namespace {

using ::testing::HasSubstr;
using lcagent::testing::ErrorOf;

// A model small enough to train in seconds on one core: 16x16 views, 2x2 patches per view.
ClipConfig TinyConfig(const WordTokenizer& tok) {
  ClipConfig c;
  c.image_resolution = 16;
  c.vision_patch_size = 8;
  c.vision_width = 32;
  c.vision_heads = 2;
  c.vision_layers = 2;
  c.transformer_width = 32;
  c.transformer_heads = 2;
  c.transformer_layers = 1;
  c.embed_dim = 32;
  c.context_length = 12;
  c.vocab_size = static_cast<int>(tok.VocabSize());
  c.eot_id = tok.EotId();
  return c;
}

TEST(TrainerTest, LossBoundaryIsAtGamma) {
  // z = s (cos - gamma): at cos == gamma the loss of a positive and of a negative are both log 2.
  const torch::Tensor scale = torch::full({}, std::log(50.0));
  const torch::Tensor cos = torch::full({1, 1}, 0.8);
  EXPECT_NEAR(MultiLabelLoss(cos, torch::ones({1, 1}), scale, 0.8, 1.0).item<double>(), std::log(2.0), 1e-6);
  EXPECT_NEAR(MultiLabelLoss(cos, torch::zeros({1, 1}), scale, 0.8, 1.0).item<double>(), std::log(2.0), 1e-6);
  // Above gamma a positive costs less than a negative.
  const torch::Tensor hi = torch::full({1, 1}, 0.9);
  EXPECT_LT(MultiLabelLoss(hi, torch::ones({1, 1}), scale, 0.8, 1.0).item<double>(),
            MultiLabelLoss(hi, torch::zeros({1, 1}), scale, 0.8, 1.0).item<double>());
}

TEST(TrainerTest, LearningRateWarmsUpThenDecaysToATenth) {
  // 100 steps, 5% warm-up: steps 0..4 climb linearly to the base rate.
  EXPECT_DOUBLE_EQ(ScheduledLearningRate(1e-3, 0.05, 0, 100), 1e-3 / 5);
  EXPECT_DOUBLE_EQ(ScheduledLearningRate(1e-3, 0.05, 4, 100), 1e-3);
  // Then cosine decay from the base (at progress 5/99) to 10% of it at the last step.
  EXPECT_DOUBLE_EQ(ScheduledLearningRate(1e-3, 0.05, 5, 100), 1e-3 * (0.1 + 0.45 * (1 + std::cos(M_PI * 5.0 / 99.0))));
  EXPECT_NEAR(ScheduledLearningRate(1e-3, 0.05, 99, 100), 1e-4, 1e-15);
  for (int64_t s = 5; s < 99; ++s) {
    EXPECT_GT(ScheduledLearningRate(1e-3, 0.05, s, 100), ScheduledLearningRate(1e-3, 0.05, s + 1, 100)) << s;
  }
  // At least one warm-up step, and a single-step run trains at the base rate.
  EXPECT_DOUBLE_EQ(ScheduledLearningRate(2e-3, 0.05, 0, 3), 2e-3);
  EXPECT_DOUBLE_EQ(ScheduledLearningRate(2e-3, 0.0, 0, 1), 2e-3);
}

TEST(TrainerTest, RandomShiftMovesViewsWithinTheBound) {
  torch::Tensor img = torch::zeros({4, 2, 16, 16, 3}, torch::kUInt8);
  img.select(2, 8).select(2, 8).fill_(255);  // one white pixel at (8, 8) in every view
  torch::Generator g1 = at::make_generator<at::CPUGeneratorImpl>(5), g2 = at::make_generator<at::CPUGeneratorImpl>(5);
  const torch::Tensor a = RandomShift(img, 2, g1), b = RandomShift(img, 2, g2);
  EXPECT_TRUE(torch::equal(a, b)) << "same generator seed, same shifts";
  EXPECT_TRUE(torch::equal(RandomShift(img, 0, g1), img));
  bool moved = false;
  for (int i = 0; i < 4; ++i) {
    for (int v = 0; v < 2; ++v) {
      const torch::Tensor nz = a[i][v].select(2, 0).nonzero();
      ASSERT_EQ(nz.size(0), 1);
      const int64_t y = nz[0][0].item<int64_t>(), x = nz[0][1].item<int64_t>();
      EXPECT_LE(std::abs(y - 8), 2);
      EXPECT_LE(std::abs(x - 8), 2);
      moved = moved || y != 8 || x != 8;
    }
  }
  EXPECT_TRUE(moved);
}

TEST(TrainerTest, RandomMirrorFlipsWholeSamplesLeftRight) {
  constexpr int64_t kSamples = 64;
  torch::Tensor img = torch::zeros({kSamples, 2, 8, 8, 3}, torch::kUInt8);
  img.select(1, 0).select(2, 1).fill_(200);  // view 0: column 1 lit
  img.select(1, 1).select(2, 6).fill_(100);  // view 1: column 6 lit
  torch::Generator g1 = at::make_generator<at::CPUGeneratorImpl>(3), g2 = at::make_generator<at::CPUGeneratorImpl>(3);
  const torch::Tensor a = RandomMirror(img, g1);
  EXPECT_TRUE(torch::equal(a, RandomMirror(img, g2))) << "same generator seed, same mirrors";
  int mirrored = 0;
  for (int64_t i = 0; i < kSamples; ++i) {
    const bool flipped = a[i][0][0][6][0].item<int>() == 200;  // column 1 -> 8 - 1 - 1
    if (flipped) {
      EXPECT_TRUE(torch::equal(a[i], img[i].flip({2}))) << "sample " << i << ": both views mirrored";
    } else {
      EXPECT_TRUE(torch::equal(a[i], img[i])) << "sample " << i << ": untouched";
    }
    mirrored += flipped;
  }
  // Binomial(64, 1/2): sd 4; 16..48 is 4 sd either side.
  EXPECT_GT(mirrored, 16);
  EXPECT_LT(mirrored, 48);
}

TEST(TrainerTest, LearnsSyntheticSquaresAboveThreshold) {
  const VlmDataset train = SyntheticSquares(640, 16, 1);
  const VlmDataset heldout = SyntheticSquares(200, 16, 2);
  const WordTokenizer tok = WordTokenizer::FromTexts(train.captions);
  torch::manual_seed(0);
  ClipModel model(TinyConfig(tok));
  TrainConfig cfg;
  cfg.epochs = 16;
  cfg.batch_size = 16;
  cfg.learning_rate = 2e-3;
  cfg.shift_pixels = 0;  // 16-pixel views: a 4-pixel shift would be a quarter of the view
  cfg.progress = false;
  const DetectionMetrics before = EvaluateVlm(model, tok, heldout, cfg.gamma);
  const TrainResult r = TrainVlm(model, tok, train, &heldout, cfg);
  ASSERT_EQ(static_cast<int>(r.history.size()), cfg.epochs);
  EXPECT_LT(r.history.back().train_loss, r.history.front().train_loss);
  EXPECT_LT(r.heldout.loss, before.loss);
  EXPECT_GE(r.heldout.Precision(), 0.95) << "tp " << r.heldout.tp << " fp " << r.heldout.fp;
  EXPECT_GE(r.heldout.Recall(), 0.95) << "tp " << r.heldout.tp << " fn " << r.heldout.fn;
  EXPECT_EQ(r.heldout.tp + r.heldout.fp + r.heldout.fn + r.heldout.tn, 200 * 6);
  EXPECT_EQ(r.heldout.per_caption.size(), 6u);
  EXPECT_GT(r.samples_per_second, 0.0);
}

// The auxiliary state loss learns its targets (the squares' positions) alongside the captions, and
// leaves the caption detector intact; without states in the data (or with NaN in them) it is
// refused, naming /states.
TEST(TrainerTest, StateLossLearnsTheStatesAndNeedsThem) {
  const VlmDataset train = SyntheticSquares(640, 16, 1);
  const VlmDataset heldout = SyntheticSquares(100, 16, 2);
  const WordTokenizer tok = WordTokenizer::FromTexts(train.captions);
  TrainConfig cfg;
  cfg.epochs = 12;
  cfg.batch_size = 16;
  cfg.shift_pixels = 0;
  // 0.1: at 1.0 the state loss crowded out this 32-wide model's caption loss (its recall fell).
  cfg.state_loss_weight = 0.1;
  cfg.progress = false;
  torch::manual_seed(0);
  ClipModel model(TinyConfig(tok));
  const DetectionMetrics before = EvaluateVlm(model, tok, heldout, cfg.gamma);
  const TrainResult r = TrainVlm(model, tok, train, &heldout, cfg);
  ASSERT_EQ(static_cast<int>(r.history.size()), cfg.epochs);
  // Standardised targets: predicting the mean scores 1; the head must do far better.
  EXPECT_GT(r.history.front().train_state_loss, 0.0);
  EXPECT_LT(r.history.back().train_state_loss, 0.5 * r.history.front().train_state_loss);
  EXPECT_LT(r.history.back().train_state_loss, 0.5);
  EXPECT_LT(r.heldout.loss, 0.5 * before.loss);
  EXPECT_GE(r.heldout.Recall(), 0.9);

  VlmDataset no_states = train;
  no_states.states = torch::Tensor();
  ClipModel other(TinyConfig(tok));
  EXPECT_THAT(ErrorOf([&] { TrainVlm(other, tok, no_states, &heldout, cfg); }), HasSubstr("/states"));
  VlmDataset corrupt = train;
  corrupt.states = train.states.clone();
  corrupt.states[3][1] = std::nanf("");
  EXPECT_THAT(ErrorOf([&] { TrainVlm(other, tok, corrupt, &heldout, cfg); }), HasSubstr("non-finite"));
  cfg.state_loss_weight = -1.0;
  EXPECT_THAT(ErrorOf([&] { TrainVlm(other, tok, train, &heldout, cfg); }), HasSubstr(">= 0"));
}

TEST(TrainerTest, SameSeedSameModel) {
  const VlmDataset data = SyntheticSquares(96, 16, 5);
  const WordTokenizer tok = WordTokenizer::FromTexts(data.captions);
  TrainConfig cfg;
  cfg.epochs = 1;
  cfg.batch_size = 16;
  cfg.progress = false;
  auto run = [&](uint64_t seed) {
    torch::manual_seed(7);
    ClipModel m(TinyConfig(tok));
    cfg.seed = seed;
    const TrainResult r = TrainVlm(m, tok, data, nullptr, cfg);
    EXPECT_EQ(r.heldout_samples, 10);
    return m->visual->proj.clone();
  };
  const torch::Tensor a = run(1), b = run(1), c = run(2);
  EXPECT_TRUE(torch::equal(a, b));
  EXPECT_FALSE(torch::equal(a, c));
}

TEST(TrainerTest, BadDataIsRejected) {
  VlmDataset data = SyntheticSquares(8, 16, 3);
  const WordTokenizer tok = WordTokenizer::FromTexts(data.captions);
  ClipModel m(TinyConfig(tok));
  TrainConfig cfg;
  cfg.progress = false;
  VlmDataset empty = data.Subset({});
  EXPECT_THAT([&] {
    try {
      TrainVlm(m, tok, empty, nullptr, cfg);
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string();
  }(), HasSubstr("empty"));
  VlmDataset big = SyntheticSquares(4, 32, 3);
  EXPECT_THROW(TrainVlm(m, tok, big, nullptr, cfg), Error);
  VlmDataset oov = data;
  oov.captions[0] = "The robot is grasping the purple object";
  EXPECT_THROW(TrainVlm(m, tok, oov, nullptr, cfg), Error);
}

TEST(TrainerTest, ResumedRunMatchesAnUninterruptedOne) {
  const VlmDataset data = SyntheticSquares(80, 16, 11);
  const VlmDataset heldout = SyntheticSquares(24, 16, 12);
  const WordTokenizer tok = WordTokenizer::FromTexts(data.captions);
  TrainConfig cfg;
  cfg.epochs = 4;
  cfg.batch_size = 16;
  cfg.shift_pixels = 2;  // the augmentation generator's state must survive the checkpoint
  cfg.mirror = true;     // (both augmentations draw from it)
  cfg.state_loss_weight = 0.5;  // the state head and its Adam state are in the checkpoint too
  cfg.eval_every = 3;
  cfg.progress = false;
  cfg.seed = 3;
  auto fresh = [&] {
    torch::manual_seed(21);
    return ClipModel(TinyConfig(tok));
  };
  ClipModel straight = fresh();
  const TrainResult full = TrainVlm(straight, tok, data, &heldout, cfg);

  const lcagent::testing::TempDir tmp;
  const std::string dir = tmp / "vlm_resume";
  TrainConfig first = cfg;
  first.checkpoint_dir = dir;
  first.stop_after_epoch = 2;
  ClipModel part = fresh();
  const TrainResult half = TrainVlm(part, tok, data, &heldout, first);
  EXPECT_EQ(half.epochs_done, 2);
  ASSERT_TRUE(std::filesystem::exists(dir + "/" + kCheckpointFile));
  std::map<std::string, std::string> meta;
  const TensorMap saved = LoadTensorFile(dir + "/" + kCheckpointFile, &meta);
  EXPECT_EQ(meta.at("format"), "lcagent-vlm-checkpoint");
  EXPECT_TRUE(saved.count("model/visual.proj") && saved.count("adam/visual.proj/exp_avg_sq") &&
              saved.count("adam/visual.proj/step") && saved.count("rng/augment") && saved.count("order/permutation") &&
              saved.count("state_head/weight") && saved.count("state_adam/weight/exp_avg"));
  EXPECT_EQ(saved.at("adam/visual.proj/step").item<int64_t>(), 2 * 5);  // 2 epochs of 5 steps

  // A different model (new random weights) continues from the checkpoint: weights, Adam, RNG restored.
  TrainConfig second = cfg;
  second.resume_from = dir;
  torch::manual_seed(99);
  ClipModel resumed(TinyConfig(tok));
  const TrainResult rest = TrainVlm(resumed, tok, data, &heldout, second);
  EXPECT_EQ(rest.resumed_from_epoch, 2);
  EXPECT_EQ(rest.epochs_done, 4);
  const auto a = straight->named_parameters(), b = resumed->named_parameters();
  ASSERT_EQ(a.size(), b.size());
  double worst = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    worst = std::max(worst, (a[i].value() - b[i].value()).abs().max().item<double>());
  }
  EXPECT_LE(worst, 1e-6);
  EXPECT_EQ(worst, 0.0) << "same thread count: expected bit-identical weights";
  // The history (epochs 3 and 4 evaluated) and the final metrics agree too.
  ASSERT_EQ(rest.history.size(), full.history.size());
  for (std::size_t i = 0; i < rest.history.size(); ++i) {
    EXPECT_EQ(rest.history[i].epoch, full.history[i].epoch);
    EXPECT_EQ(rest.history[i].heldout.tp, full.history[i].heldout.tp);
    EXPECT_DOUBLE_EQ(rest.history[i].train_loss, full.history[i].train_loss);
    EXPECT_DOUBLE_EQ(rest.history[i].train_state_loss, full.history[i].train_state_loss);
  }
  EXPECT_EQ(rest.heldout.fp, full.heldout.fp);
}

TEST(TrainerTest, ResumeRejectsAMismatchedRun) {
  const VlmDataset data = SyntheticSquares(32, 16, 13);
  const WordTokenizer tok = WordTokenizer::FromTexts(data.captions);
  const lcagent::testing::TempDir tmp;
  const std::string dir = tmp / "vlm_resume_bad";
  TrainConfig cfg;
  cfg.epochs = 2;
  cfg.batch_size = 16;
  cfg.progress = false;
  cfg.checkpoint_dir = dir;
  cfg.stop_after_epoch = 1;
  ClipModel m(TinyConfig(tok));
  TrainVlm(m, tok, data, nullptr, cfg);
  TrainConfig other = cfg;
  other.checkpoint_dir.clear();
  other.stop_after_epoch = 0;
  other.resume_from = dir;
  other.learning_rate = 1e-3;
  EXPECT_THAT(ErrorOf([&] { TrainVlm(m, tok, data, nullptr, other); }),
              ::testing::AllOf(HasSubstr("other settings or data"), HasSubstr("learning_rate 0.002 (checkpoint) vs 0.001")));
  other.learning_rate = cfg.learning_rate;
  const VlmDataset more = SyntheticSquares(40, 16, 13);
  EXPECT_THAT(ErrorOf([&] { TrainVlm(m, tok, more, nullptr, other); }), HasSubstr("train_samples"));
  ClipConfig wider = TinyConfig(tok);
  wider.vision_width = 48;
  ClipModel w(wider);
  EXPECT_THAT(ErrorOf([&] { TrainVlm(w, tok, data, nullptr, other); }),
              ::testing::AllOf(HasSubstr("different model"), HasSubstr("vision_width")));
  other.mirror = true;
  EXPECT_THAT(ErrorOf([&] { TrainVlm(m, tok, data, nullptr, other); }), HasSubstr("mirror false (checkpoint) vs true"));
  other.mirror = false;
  // A checkpoint from before the mirror option and the state loss (neither key) resumes as a run without them.
  {
    const std::string file = dir + "/" + kCheckpointFile;
    std::map<std::string, std::string> meta;
    const TensorMap saved = LoadTensorFile(file, &meta);
    nlohmann::json run = nlohmann::json::parse(meta.at("run"));
    ASSERT_TRUE(run.contains("mirror"));
    run.erase("mirror");
    ASSERT_TRUE(run.contains("state_loss_weight"));
    run.erase("state_loss_weight");
    meta["run"] = run.dump();
    std::vector<std::pair<std::string, torch::Tensor>> tensors(saved.begin(), saved.end());
    SaveTensorFile(file, tensors, meta);
  }
  EXPECT_EQ(TrainVlm(m, tok, data, nullptr, other).epochs_done, 2);
  other.resume_from = dir + "/nothing_here";
  EXPECT_THAT(ErrorOf([&] { TrainVlm(m, tok, data, nullptr, other); }), HasSubstr("not found"));
}

}  // namespace
}  // namespace lcagent::vlm

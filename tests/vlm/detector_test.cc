#include "vlm/detector.h"

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <thread>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <torch/torch.h>

#include "core/caption.h"
#include "core/error.h"
#include "error_of.h"
#include "temp_dir.h"
#include "vlm/synthetic_data.h"
#include "vlm/word_tokenizer.h"

namespace lcagent::vlm {
namespace {

using ::testing::HasSubstr;

std::vector<std::string> CaptionTexts() {
  std::vector<std::string> t;
  for (const Caption& c : AllCaptions()) t.push_back(CaptionText(c));
  return t;
}

// An untrained detector over 16x16 two-view inputs (behaviour, not accuracy, is under test).
Detector SmallDetector(uint64_t seed = 0) {
  auto tok = std::make_shared<WordTokenizer>(WordTokenizer::FromTexts(CaptionTexts()));
  ClipConfig c;
  c.image_resolution = 16;
  c.vision_patch_size = 8;
  c.vision_width = 32;
  c.transformer_width = 32;
  c.vision_layers = 1;
  c.transformer_layers = 1;
  c.vocab_size = static_cast<int>(tok->VocabSize());
  c.eot_id = tok->EotId();
  torch::manual_seed(seed);
  return Detector(ClipModel(c), tok, /*chunk=*/4);
}

using lcagent::testing::ErrorOf;

TEST(DetectorTest, EmbeddingsAreNormalisedAndScoresAreCosines) {
  const Detector d = SmallDetector();
  const VlmDataset data = SyntheticSquares(10, 16, 4);  // 10 > chunk 4: exercises batching
  const torch::Tensor img = d.Embed(data.images);
  const torch::Tensor txt = d.Embed(CaptionTexts());
  ASSERT_EQ(img.sizes(), (std::vector<int64_t>{10, 128}));
  ASSERT_EQ(txt.sizes(), (std::vector<int64_t>{9, 128}));
  EXPECT_TRUE(torch::allclose(img.norm(2, -1), torch::ones({10}), 1e-5, 1e-5));
  EXPECT_TRUE(torch::allclose(txt.norm(2, -1), torch::ones({9}), 1e-5, 1e-5));
  const torch::Tensor s = d.Scores(data.images, CaptionTexts());
  EXPECT_TRUE(torch::allclose(s, Detector::Scores(img, txt), 1e-5, 1e-5));
  EXPECT_TRUE(torch::equal(d.Detect(data.images, CaptionTexts()), s.gt(0.8)));
  EXPECT_TRUE(torch::equal(d.Detect(data.images, CaptionTexts(), 0.0), s.gt(0.0)));
  EXPECT_DOUBLE_EQ(d.gamma(), 0.8);
  // Batched equals one-by-one.
  EXPECT_TRUE(torch::allclose(d.Embed(data.images.slice(0, 7, 8)), img.slice(0, 7, 8), 1e-5, 1e-5));
  EXPECT_FALSE(img.requires_grad());
}

TEST(DetectorTest, RejectsUnknownWordsAndBadImages) {
  const Detector d = SmallDetector();
  EXPECT_THAT(ErrorOf([&] { d.Embed(std::vector<std::string>{"The robot is grasping the yellow object"}); }),
              HasSubstr("'yellow'"));
  EXPECT_THAT(ErrorOf([&] { d.Embed(torch::zeros({1, 2, 16, 16, 3}, torch::kFloat32)); }), HasSubstr("uint8"));
  EXPECT_THROW(d.Embed(torch::zeros({1, 1, 16, 16, 3}, torch::kUInt8)), Error);
}

TEST(DetectorTest, ConcurrentReadersGetTheSerialResults) {
  const Detector d = SmallDetector();
  const VlmDataset data = SyntheticSquares(6, 16, 9);
  const torch::Tensor expected = d.Scores(data.images, CaptionTexts());
  std::vector<torch::Tensor> got(4);
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t) {
    threads.emplace_back([&, t] {
      for (int k = 0; k < 5; ++k) got[static_cast<std::size_t>(t)] = d.Scores(data.images, CaptionTexts());
    });
  }
  for (std::thread& t : threads) t.join();
  for (const torch::Tensor& g : got) EXPECT_TRUE(torch::allclose(g, expected, 1e-5, 1e-5));
}

TEST(DetectorTest, SaveLoadRoundTripAndMismatchedDirectories) {
  const Detector d = SmallDetector(1);
  const lcagent::testing::TempDir tmp;
  const std::string dir = tmp / "vlm_model";
  d.Save(dir);
  for (const char* f : {"model.safetensors", "config.json", "vocab.txt"}) EXPECT_TRUE(std::filesystem::exists(dir + "/" + f)) << f;
  const Detector back = Detector::Load(dir);
  const VlmDataset data = SyntheticSquares(3, 16, 2);
  EXPECT_TRUE(torch::allclose(back.Scores(data.images, CaptionTexts()), d.Scores(data.images, CaptionTexts()), 1e-6, 1e-6));
  EXPECT_EQ(back.config().num_views, 2);

  // A vocabulary of a different size.
  const std::string other = tmp / "vocab_other";
  std::filesystem::create_directories(other);
  WordTokenizer::FromTexts({"The robot is grasping the red object"}).Save(other);
  EXPECT_THAT(ErrorOf([&] { Detector::Load(dir, other + "/vocab.txt"); }), HasSubstr("vocab_size"));
  // A config whose architecture disagrees with the weights.
  std::ifstream in(dir + "/config.json");
  nlohmann::json j = nlohmann::json::parse(in);
  in.close();
  j["constructor_args"]["vision_layers"] = 2;
  std::ofstream(dir + "/config.json") << j.dump();
  EXPECT_THAT(ErrorOf([&] { Detector::Load(dir); }), HasSubstr("visual.transformer.resblocks.1"));
  // Missing pieces.
  std::filesystem::remove(dir + "/vocab.txt");
  EXPECT_THAT(ErrorOf([&] { Detector::Load(dir); }), HasSubstr("vocab.txt"));
  std::filesystem::remove_all(dir);
  EXPECT_THAT(ErrorOf([&] { Detector::Load(dir); }), HasSubstr("no config.json"));
}

TEST(DetectorTest, OpenAiConfigWithAForeignVocabularyIsRefused) {
  // The fixture model has a random 100-id vocabulary; pairing it with the real BPE (49408 ids)
  // must fail loudly rather than index garbage.
  const std::string fx = LCAGENT_FIXTURE_DIR;
  const std::string msg = ErrorOf([&] { Detector::Load(fx + "/clip", fx + "/clip_tokenizer/bpe_simple_vocab_16e6.txt.gz"); });
  EXPECT_THAT(msg, HasSubstr("vocab_size 100"));
  EXPECT_THAT(msg, HasSubstr("49408"));
}

}  // namespace
}  // namespace lcagent::vlm

#include "vlm/model_spec.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <torch/torch.h>

#include "error_of.h"
#include "vlm/synthetic_data.h"

namespace lcagent::vlm {
namespace {

using ::testing::HasSubstr;
using lcagent::testing::ErrorOf;

const std::string kFixtures = LCAGENT_FIXTURE_DIR;

// The from-scratch model takes its views and vocabulary from the data and its ViT size from the spec.
TEST(ModelSpecTest, FromScratchFollowsTheDataAndTheSpec) {
  const VlmDataset data = SyntheticSquares(4, 16, 1);
  ModelSpec spec;
  spec.vision_width = 32, spec.vision_layers = 1, spec.vision_heads = 2, spec.patch_size = 8;
  const BuiltModel b = BuildModel(spec, data, 0.7);
  const ClipConfig& c = b.model->config;
  EXPECT_EQ(c.num_views, 2);
  EXPECT_EQ(c.image_resolution, 16);
  EXPECT_EQ(c.vision_width, 32);
  EXPECT_EQ(c.vision_layers, 1);
  EXPECT_EQ(c.vision_heads, 2);
  EXPECT_EQ(c.vision_patch_size, 8);
  EXPECT_DOUBLE_EQ(c.gamma, 0.7);
  EXPECT_EQ(c.vocab_size, static_cast<int>(b.tokenizer->VocabSize()));
  EXPECT_EQ(b.initialised_tensors, 0);
  for (const std::string& caption : data.captions) EXPECT_FALSE(b.tokenizer->EncodeRow(caption, c.context_length).empty());
}

// The same seed gives the same weights (the study and vlm-train seed torch before building).
TEST(ModelSpecTest, WeightsComeFromTorchsSeededGenerator) {
  const VlmDataset data = SyntheticSquares(2, 16, 1);
  ModelSpec spec;
  spec.patch_size = 8;
  torch::manual_seed(3);
  const BuiltModel a = BuildModel(spec, data, 0.8);
  torch::manual_seed(3);
  const BuiltModel b = BuildModel(spec, data, 0.8);
  EXPECT_TRUE(torch::equal(a.model->logit_scale, b.model->logit_scale));
  const auto pa = a.model->parameters(), pb = b.model->parameters();
  ASSERT_EQ(pa.size(), pb.size());
  for (std::size_t i = 0; i < pa.size(); ++i) EXPECT_TRUE(torch::equal(pa[i], pb[i])) << i;
}

TEST(ModelSpecTest, InconsistentSizesNameTheSettings) {
  const VlmDataset data = SyntheticSquares(2, 16, 1);
  ModelSpec spec;
  spec.vision_width = 30, spec.vision_heads = 4, spec.patch_size = 8;
  EXPECT_THAT(ErrorOf([&] { BuildModel(spec, data, 0.8); }), HasSubstr("(set by --vision-width"));
  spec = ModelSpec{};
  spec.patch_size = 5;  // does not divide 16
  EXPECT_THAT(ErrorOf([&] { BuildModel(spec, data, 0.8); }), HasSubstr("--patch-size"));
}

TEST(ModelSpecTest, InitRefusesSizesAndNeedsItsFiles) {
  const VlmDataset data = SyntheticSquares(2, 16, 1);
  ModelSpec spec;
  spec.init = kFixtures + "/clip/model.safetensors";
  spec.vision_layers = 5;
  EXPECT_THAT(ErrorOf([&] { BuildModel(spec, data, 0.8); }), HasSubstr("size a from-scratch model"));
  spec.vision_layers = ModelSpec{}.vision_layers;
  EXPECT_THAT(ErrorOf([&] { BuildModel(spec, data, 0.8); }), HasSubstr("--init needs --init-config"));
  spec.init_config = kFixtures + "/clip/no_such_config.json";
  spec.tokenizer_file = kFixtures + "/clip_tokenizer/bpe_simple_vocab_16e6.txt.gz";
  EXPECT_THAT(ErrorOf([&] { BuildModel(spec, data, 0.8); }), HasSubstr("cannot open --init-config"));
}

// With init, the fixture's architecture is built for the data's views and its weights are loaded
// (or not, when a checkpoint will replace them).
TEST(ModelSpecTest, InitLoadsTheOpenAiWeights) {
  const VlmDataset data = SyntheticSquares(2, 16, 1);
  ModelSpec spec;
  spec.init = kFixtures + "/clip/model.safetensors";
  spec.init_config = kFixtures + "/clip/config.json";
  spec.tokenizer_file = kFixtures + "/clip_tokenizer/bpe_simple_vocab_16e6.txt.gz";
  const BuiltModel b = BuildModel(spec, data, 0.75);
  EXPECT_GT(b.initialised_tensors, 0);
  EXPECT_EQ(b.model->config.num_views, 2);
  EXPECT_EQ(b.model->config.image_resolution, 16);
  EXPECT_EQ(b.model->config.vision_width, 64);  // the fixture's, not ModelSpec's
  EXPECT_DOUBLE_EQ(b.model->config.gamma, 0.75);
  EXPECT_EQ(BuildModel(spec, data, 0.75, /*load_weights=*/false).initialised_tensors, 0);
}

TEST(ModelSpecTest, JsonNamesEverySetting) {
  ModelSpec spec;
  spec.init = "w.safetensors";
  spec.vision_heads = 4;
  const nlohmann::json j = spec.ToJson();
  EXPECT_EQ(j.at("init"), "w.safetensors");
  EXPECT_EQ(j.at("vision_heads"), 4);
  for (const char* key : {"init_config", "tokenizer_file", "vision_width", "vision_layers", "patch_size"}) {
    EXPECT_TRUE(j.contains(key)) << key;
  }
}

}  // namespace
}  // namespace lcagent::vlm

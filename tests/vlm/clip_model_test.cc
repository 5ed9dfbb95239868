#include "vlm/clip_model.h"

#include <fstream>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <torch/torch.h>

#include "core/error.h"
#include "nn/state_dict_loader.h"
#include "nn/tensor_file.h"
#include "vlm/clip_init.h"
#include "temp_dir.h"

namespace lcagent::vlm {
namespace {

using ::testing::HasSubstr;

const std::string kClip = std::string(LCAGENT_FIXTURE_DIR) + "/clip";

ClipConfig FixtureConfig() {
  std::ifstream in(kClip + "/config.json");
  return ClipConfigFromJson(nlohmann::json::parse(in), kClip + "/config.json");
}

// The message of the lcagent::Error that loading `path` into a model of `c` throws ("" if none).
std::string LoadError(const ClipConfig& c, const std::string& path) {
  torch::manual_seed(0);
  ClipModel m(c);
  try {
    LoadStateDictFile(*m, path);
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(ClipModelTest, ConfigTakesHeadsFromTheFile) {
  const ClipConfig c = FixtureConfig();
  EXPECT_EQ(c.transformer_heads, 2);
  EXPECT_EQ(c.vision_heads, 1);
  EXPECT_EQ(c.num_views, 1);
  EXPECT_EQ(c.pooling, "argmax");
  const ClipConfig back = ClipConfigFromJson(ClipConfigToJson(c), "roundtrip");
  EXPECT_EQ(back.transformer_heads, 2);
  EXPECT_EQ(back.vision_heads, 1);
  EXPECT_EQ(ClipConfigToJson(back), ClipConfigToJson(c));
}

TEST(ClipModelTest, ReproducesTheOpenAiFixture) {
  const ClipConfig c = FixtureConfig();
  ClipModel model(c);
  const StateDictLoadReport r = LoadStateDictFile(*model, kClip + "/model.safetensors");
  EXPECT_EQ(r.loaded, 62);
  model->eval();
  torch::NoGradGuard no_grad;
  const TensorMap e = LoadTensorFile(kClip + "/expected.safetensors");
  const torch::Tensor img = model->EncodeImage(e.at("images"));
  const torch::Tensor txt = model->EncodeText(e.at("text_tokens"));
  const torch::Tensor logits = model->forward(e.at("images"), e.at("text_tokens"));
  EXPECT_TRUE(torch::allclose(img, e.at("image_features"), 1e-4, 1e-4))
      << (img - e.at("image_features")).abs().max().item<float>();
  EXPECT_TRUE(torch::allclose(txt, e.at("text_features"), 1e-4, 1e-4))
      << (txt - e.at("text_features")).abs().max().item<float>();
  EXPECT_TRUE(torch::allclose(logits, e.at("logits_per_image"), 1e-4, 1e-4)) << logits;
  // Same images from the raw float file.
  std::ifstream raw(kClip + "/images.f32", std::ios::binary);
  std::vector<float> px(2 * 3 * 32 * 32);
  raw.read(reinterpret_cast<char*>(px.data()), static_cast<std::streamsize>(px.size() * 4));
  EXPECT_TRUE(torch::equal(torch::from_blob(px.data(), {2, 3, 32, 32}), e.at("images")));
}

TEST(ClipModelTest, OneTextHeadWouldNotMatch) {
  ClipConfig c = FixtureConfig();
  c.transformer_heads = 1;  // OpenAI's build_model rule; the fixture proves it is wrong here
  ClipModel model(c);
  LoadStateDictFile(*model, kClip + "/model.safetensors");
  model->eval();
  torch::NoGradGuard no_grad;
  const TensorMap e = LoadTensorFile(kClip + "/expected.safetensors");
  EXPECT_FALSE(torch::allclose(model->EncodeText(e.at("text_tokens")), e.at("text_features"), 1e-4, 1e-4));
}

TEST(ClipModelTest, MismatchedConfigsNameTheCulpritTensor) {
  ClipConfig c = FixtureConfig();
  c.embed_dim = 16;
  std::string msg = LoadError(c, kClip + "/model.safetensors");
  EXPECT_THAT(msg, HasSubstr("has shape [64, 32]"));
  EXPECT_THAT(msg, HasSubstr("model.safetensors"));
  c = FixtureConfig();
  c.vision_layers = 1;
  EXPECT_THAT(LoadError(c, kClip + "/model.safetensors"), HasSubstr("visual.transformer.resblocks.1"));
  c = FixtureConfig();
  c.vision_layers = 3;
  msg = LoadError(c, kClip + "/model.safetensors");
  EXPECT_THAT(msg, HasSubstr("missing"));
  EXPECT_THAT(msg, HasSubstr("visual.transformer.resblocks.2"));
}

TEST(ClipModelTest, BadWeightFilesAreClearErrors) {
  const ClipConfig c = FixtureConfig();
  TensorMap t = LoadTensorFile(kClip + "/model.safetensors");
  const lcagent::testing::TempDir tmp;
  const std::string dir = tmp.path();
  // Wrong dtype.
  std::vector<std::pair<std::string, torch::Tensor>> rows(t.begin(), t.end());
  for (auto& [name, x] : rows)
    if (name == "logit_scale") x = x.to(torch::kFloat64);
  SaveTensorFile(dir + "/f64.safetensors", rows);
  EXPECT_THAT(LoadError(c, dir + "/f64.safetensors"), HasSubstr("'logit_scale'"));
  // Missing tensor.
  rows.assign(t.begin(), t.end());
  rows.erase(std::remove_if(rows.begin(), rows.end(), [](const auto& r) { return r.first == "visual.ln_post.bias"; }),
             rows.end());
  SaveTensorFile(dir + "/missing.safetensors", rows);
  EXPECT_THAT(LoadError(c, dir + "/missing.safetensors"), HasSubstr("visual.ln_post.bias"));
  // Truncated file.
  std::ifstream in(kClip + "/model.safetensors", std::ios::binary);
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::ofstream(dir + "/cut.safetensors", std::ios::binary).write(bytes.data(), 500000);
  const std::string msg = LoadError(c, dir + "/cut.safetensors");
  EXPECT_THAT(msg, HasSubstr("cut.safetensors"));
  EXPECT_THAT(msg, HasSubstr("past the end"));
}

TEST(ClipModelTest, TwoViewsGiveEachViewItsOwnPositions) {
  ClipConfig c;
  c.image_resolution = 32;
  c.vision_patch_size = 16;
  c.vision_width = 32;
  c.transformer_width = 32;
  c.embed_dim = 16;
  torch::manual_seed(3);
  ClipModel m(c);
  m->eval();
  torch::NoGradGuard no_grad;
  EXPECT_EQ(m->visual->positional_embedding.size(0), 1 + 2 * 2 * 2);
  const torch::Tensor x = torch::randn({3, 2, 3, 32, 32});
  const torch::Tensor y = m->EncodeImage(x);
  EXPECT_EQ(y.sizes(), (std::vector<int64_t>{3, 16}));
  const torch::Tensor swapped = m->EncodeImage(x.flip({1}));
  EXPECT_FALSE(torch::allclose(y, swapped, 1e-3, 1e-3)) << "views must not be interchangeable";
  // Batch independence.
  EXPECT_TRUE(torch::allclose(m->EncodeImage(x.slice(0, 1, 2)), y.slice(0, 1, 2), 1e-5, 1e-5));
  EXPECT_THROW(m->EncodeImage(torch::randn({1, 3, 32, 32})), Error);
  EXPECT_THROW(m->EncodeText(torch::zeros({2, 5}, torch::kInt64)), Error);
}

TEST(ClipModelTest, PreprocessChecksLayoutAndNormalises) {
  ClipConfig c;
  c.image_resolution = 4;
  c.vision_patch_size = 2;
  torch::Tensor rgb = torch::full({1, 2, 4, 4, 3}, 255, torch::kUInt8);
  const torch::Tensor x = PreprocessImages(rgb, c);
  EXPECT_EQ(x.sizes(), (std::vector<int64_t>{1, 2, 3, 4, 4}));
  EXPECT_NEAR(x[0][0][0][0][0].item<float>(), (1 - 0.48145466) / 0.26862954, 1e-5);
  EXPECT_THROW(PreprocessImages(rgb.to(torch::kFloat32), c), Error);
  EXPECT_THROW(PreprocessImages(torch::zeros({1, 1, 4, 4, 3}, torch::kUInt8), c), Error);
}

TEST(ClipModelTest, InvalidConfigsAreRejected) {
  ClipConfig c;
  c.vision_patch_size = 15;
  EXPECT_THROW(c.Validate(), Error);
  c = ClipConfig();
  c.transformer_heads = 3;
  EXPECT_THROW(c.Validate(), Error);
  EXPECT_THROW(ClipConfigFromJson(nlohmann::json::object(), "x"), Error);
}

// Found by the config fuzz target (tests/fuzz/config_json_fuzz.cc, under UBSan): an integer key
// given as a float (1e30) went through nlohmann's get<int>, a cast that is undefined behaviour out
// of int's range; a float or an integer beyond int is now refused, naming the key.
TEST(ClipModelTest, AFloatOrAnOutOfRangeIntegerForAnIntegerKeyIsRefusedByName) {
  std::ifstream in(kClip + "/config.json");
  const nlohmann::json good = nlohmann::json::parse(in);
  for (const nlohmann::json bad : {nlohmann::json(1e30), nlohmann::json(64.0), nlohmann::json(int64_t{1} << 40)}) {
    nlohmann::json j = good;
    j["constructor_args"]["embed_dim"] = bad;
    try {
      ClipConfigFromJson(j, "config.json");
      ADD_FAILURE() << "accepted embed_dim " << bad.dump();
    } catch (const Error& e) {
      EXPECT_THAT(e.what(), HasSubstr("key 'embed_dim' must be an integer")) << bad.dump();
    }
  }
}

}  // namespace
}  // namespace lcagent::vlm

namespace lcagent::vlm {
namespace {

TEST(ClipInitTest, TwoViewModelStartsFromOpenAiWeights) {
  ClipConfig c = FixtureConfig();
  c.num_views = 2;
  ClipModel m(c);
  const StateDictLoadReport r = InitFromClipWeights(m, kClip + "/model.safetensors");
  EXPECT_EQ(r.loaded, 62);
  const TensorMap f = LoadTensorFile(kClip + "/model.safetensors");
  const torch::Tensor pos = m->visual->positional_embedding;
  ASSERT_EQ(pos.size(0), 1 + 2 * 16);
  EXPECT_TRUE(torch::equal(pos.slice(0, 1, 17), f.at("visual.positional_embedding").slice(0, 1)));
  EXPECT_TRUE(torch::equal(pos.slice(0, 17, 33), f.at("visual.positional_embedding").slice(0, 1)));
  m->eval();
  torch::NoGradGuard no_grad;
  const TensorMap e = LoadTensorFile(kClip + "/expected.safetensors");
  EXPECT_TRUE(torch::allclose(m->EncodeText(e.at("text_tokens")), e.at("text_features"), 1e-4, 1e-4));
  EXPECT_EQ(m->EncodeImage(torch::randn({1, 2, 3, 32, 32})).size(1), 32);
}

TEST(ClipInitTest, ResizesTheGridAndRefusesAForeignVocabulary) {
  ClipConfig c = FixtureConfig();
  c.image_resolution = 64;  // grid 8 instead of 4
  c.context_length = 8;     // keep the first 8 text positions
  ClipModel m(c);
  InitFromClipWeights(m, kClip + "/model.safetensors");
  EXPECT_EQ(m->visual->positional_embedding.size(0), 65);
  c = FixtureConfig();
  c.vocab_size = 14;  // a word-tokenizer model
  ClipModel w(c);
  try {
    InitFromClipWeights(w, kClip + "/model.safetensors");
    FAIL();
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("token_embedding.weight"));
  }
}

}  // namespace
}  // namespace lcagent::vlm

#include "planner/t5_model.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "core/error.h"
#include "nn/tensor_file.h"
#include "temp_dir.h"

namespace lcagent {
namespace {

namespace fs = std::filesystem;

const std::string kFixture = std::string(LCAGENT_FIXTURE_DIR) + "/t5";

class T5FixtureTest : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!fs::exists(kFixture + "/model.safetensors")) GTEST_SKIP() << "no T5 fixture at " << kFixture;
    config_ = ReadT5Config(kFixture + "/config.json");
    model_ = T5Model(config_);
    LoadT5Weights(model_, kFixture + "/model.safetensors");
    model_->eval();
    expected_ = LoadTensorFile(kFixture + "/expected.safetensors");
  }
  const torch::Tensor& Expected(const std::string& name) {
    auto it = expected_.find(name);
    if (it == expected_.end()) throw Error("fixture lacks " + name);
    return it->second;
  }
  T5Config config_;
  T5Model model_{nullptr};
  TensorMap expected_;
};

TEST_F(T5FixtureTest, ConfigMatchesTheFixtureTable) {
  EXPECT_EQ(config_.vocab_size, 64);
  EXPECT_EQ(config_.d_model, 32);
  EXPECT_EQ(config_.num_heads, 4);
  EXPECT_EQ(config_.d_kv, 8);
  EXPECT_TRUE(config_.gated);
  EXPECT_EQ(config_.activation, "gelu_new");
  EXPECT_FALSE(config_.tie_word_embeddings);
  int64_t n = 0;
  for (const torch::Tensor& p : model_->parameters()) n += p.numel();
  EXPECT_EQ(T5ParameterCount(config_), n);
  EXPECT_EQ(n, 53888);  // 52 float32 tensors: 215,552 bytes of the 221,320-byte file
}

TEST_F(T5FixtureTest, EncoderStatesMatch) {
  torch::NoGradGuard g;
  const torch::Tensor enc = model_->Encode(Expected("input_ids"), Expected("attention_mask"));
  const torch::Tensor want = Expected("encoder_last_hidden_state");
  ASSERT_EQ(enc.sizes(), want.sizes());
  EXPECT_TRUE(torch::allclose(enc, want, 1e-4, 1e-4)) << (enc - want).abs().max().item<float>();
}

TEST_F(T5FixtureTest, DecoderLogitsMatch) {
  torch::NoGradGuard g;
  const torch::Tensor enc = model_->Encode(Expected("input_ids"), Expected("attention_mask"));
  const torch::Tensor logits = model_->DecodeLogits(Expected("decoder_input_ids"), enc, Expected("attention_mask"));
  const torch::Tensor want = Expected("decoder_logits");
  ASSERT_EQ(logits.sizes(), want.sizes());
  EXPECT_TRUE(torch::allclose(logits, want, 1e-4, 1e-4)) << (logits - want).abs().max().item<float>();
}

TEST_F(T5FixtureTest, GreedyDecodingWithKvCacheMatchesIdsAndStepLogits) {
  torch::NoGradGuard g;
  const T5GreedyOutput out = model_->GreedyDecode(Expected("input_ids"), Expected("attention_mask"), 6, true);
  EXPECT_TRUE(torch::equal(out.ids, Expected("greedy_ids"))) << out.ids;
  const torch::Tensor want = Expected("greedy_step_logits");
  ASSERT_EQ(out.step_logits.sizes(), want.sizes());
  EXPECT_TRUE(torch::allclose(out.step_logits, want, 1e-4, 1e-4)) << (out.step_logits - want).abs().max().item<float>();
}

TEST_F(T5FixtureTest, MaxNewTokensBoundsDecodingAndCachedStepsEqualTeacherForcing) {
  torch::NoGradGuard g;
  const T5GreedyOutput out = model_->GreedyDecode(Expected("input_ids"), Expected("attention_mask"), 3, true);
  EXPECT_EQ(out.ids.size(1), 4);
  // The cache path and the full causal pass agree on the same prefix.
  const torch::Tensor enc = model_->Encode(Expected("input_ids"), Expected("attention_mask"));
  const torch::Tensor full = model_->DecodeLogits(out.ids.slice(1, 0, 3), enc, Expected("attention_mask"));
  EXPECT_TRUE(torch::allclose(full, out.step_logits, 1e-4, 1e-4));
}

TEST_F(T5FixtureTest, WrongConfigIsNamedByTheLoader) {
  T5Config wrong = config_;
  wrong.d_ff = 48;
  T5Model m(wrong);
  try {
    LoadT5Weights(m, kFixture + "/model.safetensors");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("DenseReluDense"), std::string::npos) << e.what();
  }
  wrong = config_;
  wrong.num_layers = 3;
  T5Model m3(wrong);
  try {
    LoadT5Weights(m3, kFixture + "/model.safetensors");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("encoder.block.2"), std::string::npos) << e.what();
  }
}

TEST(T5ConfigTest, MissingKeysAndUnsupportedActivationsAreErrors) {
  const testing::TempDir tmp;
  const fs::path dir = tmp.path();
  const std::string path = (dir / "config.json").string();
  std::ofstream(path) << R"({"vocab_size": 10, "d_model": 8})";
  try {
    ReadT5Config(path);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("d_kv"), std::string::npos) << e.what();
  }
  std::ofstream(path, std::ios::trunc) << R"({"vocab_size": 10, "d_model": 8, "d_kv": 2, "d_ff": 8,
      "num_layers": 1, "num_heads": 4, "feed_forward_proj": "swiglu"})";
  EXPECT_THROW(ReadT5Config(path), Error);
}

// A key of another type than the one read (a string epsilon, a number for the activation, a
// string flag) escaped as nlohmann's type_error, not as the file's lcagent::Error.
TEST(T5ConfigTest, AKeyOfTheWrongTypeIsAnErrorNamingTheFile) {
  const testing::TempDir tmp;
  const std::string path = (fs::path(tmp.path()) / "config.json").string();
  const std::string sizes = R"("vocab_size": 10, "d_model": 8, "d_kv": 2, "d_ff": 8, "num_layers": 1, "num_heads": 4)";
  for (const char* bad : {R"("layer_norm_epsilon": "small")", R"("feed_forward_proj": 3)", R"("tie_word_embeddings": "yes")"}) {
    std::ofstream(path, std::ios::trunc) << "{" << sizes << ", " << bad << "}";
    try {
      ReadT5Config(path);
      ADD_FAILURE() << "accepted " << bad;
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find("T5 config '" + path + "': a key holds a value of the wrong type"),
                std::string::npos)
          << e.what();
    }
  }
}

TEST(T5ConfigTest, FlopsModelOfFlanT5Base) {
  const T5Config base;  // defaults are flan-t5-base
  // flan-t5-base has about 248M parameters.
  EXPECT_EQ(T5ParameterCount(base), 247577856);
  // A decode step costs about 2 x (decoder weights touched + LM head).
  EXPECT_GT(T5DecodeStepFlops(base, 200, 10), 2.0 * 32128 * 768);
}

}  // namespace
}  // namespace lcagent

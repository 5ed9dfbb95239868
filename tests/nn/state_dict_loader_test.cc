#include "nn/state_dict_loader.h"

#include <cmath>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <torch/torch.h>

#include "core/error.h"
#include "nn/tensor_file.h"
#include "temp_dir.h"

namespace lcagent {
namespace {

using ::testing::HasSubstr;

// A tiny module with a submodule, a 0-d parameter and a buffer.
struct TinyImpl : torch::nn::Module {
  TinyImpl() {
    fc = register_module("fc", torch::nn::Linear(3, 2));
    scale = register_parameter("scale", torch::zeros({}));
    count = register_buffer("count", torch::zeros({2}, torch::kInt64));
  }
  torch::nn::Linear fc{nullptr};
  torch::Tensor scale, count;
};
TORCH_MODULE(Tiny);

// Tensors that fit Tiny exactly.
TensorMap GoodTensors() {
  return {{"fc.weight", torch::arange(6, torch::kFloat32).reshape({2, 3})},
          {"fc.bias", torch::tensor({0.5f, -0.5f})},
          {"scale", torch::tensor(2.5f)},
          {"count", torch::tensor({3, 4}, torch::kInt64)}};
}

// The lcagent::Error message of loading `t` into a fresh Tiny ("" if none).
std::string LoadError(const TensorMap& t, const StateDictLoadOptions& o = {}) {
  Tiny m;
  try {
    LoadStateDict(*m, t, "w.safetensors", o);
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(TensorFileTest, RoundTripAllDtypesAndScalars) {
  const testing::TempDir dir;
  const std::string path = dir / "tf.safetensors";
  const std::vector<std::pair<std::string, torch::Tensor>> in = {
      {"f32", torch::randn({2, 3})},
      {"f64", torch::randn({4}, torch::kFloat64)},
      {"bf16", torch::randn({5}).to(torch::kBFloat16)},
      {"f16", torch::randn({5}).to(torch::kFloat16)},
      {"i64", torch::tensor({1, -2, 3}, torch::kInt64)},
      {"u8", torch::tensor({1, 2}, torch::kUInt8)},
      {"b", torch::tensor({true, false})},
      {"scalar", torch::tensor(3.5f)},
      {"strided", torch::arange(12, torch::kFloat32).reshape({3, 4}).t()},  // non-contiguous input
  };
  SaveTensorFile(path, in, {{"note", "x"}});
  std::map<std::string, std::string> meta;
  const TensorMap out = LoadTensorFile(path, &meta);
  EXPECT_EQ(meta.at("note"), "x");
  ASSERT_EQ(out.size(), in.size());
  for (const auto& [name, t] : in) {
    const torch::Tensor& o = out.at(name);
    EXPECT_EQ(o.scalar_type(), t.scalar_type()) << name;
    EXPECT_TRUE(o.sizes().equals(t.sizes())) << name;
    EXPECT_TRUE(torch::equal(o, t)) << name;
  }
  EXPECT_EQ(out.at("scalar").dim(), 0);
}

TEST(StateDictLoaderTest, LoadsEveryParameterAndBuffer) {
  Tiny m;
  const StateDictLoadReport r = LoadStateDict(*m, GoodTensors(), "mem");
  EXPECT_EQ(r.loaded, 4);
  EXPECT_TRUE(torch::equal(m->fc->weight, GoodTensors().at("fc.weight")));
  EXPECT_FLOAT_EQ(m->scale.item<float>(), 2.5f);
  EXPECT_EQ(m->count[1].item<std::int64_t>(), 4);
}

TEST(StateDictLoaderTest, SaveThenLoadRestoresTheModule) {
  const testing::TempDir dir;
  const std::string path = dir / "tiny.safetensors";
  Tiny a, b;
  SaveStateDict(*a, path, {}, [](const std::string& n) { return "model." + n; });
  StateDictLoadOptions o;
  o.map_name = [](const std::string& n) { return "model." + n; };
  LoadStateDictFile(*b, path, o);
  EXPECT_TRUE(torch::equal(a->fc->weight, b->fc->weight));
  EXPECT_TRUE(torch::equal(a->fc->bias, b->fc->bias));
}

TEST(StateDictLoaderTest, WrongShapeNamesTheTensor) {
  TensorMap t = GoodTensors();
  t["fc.weight"] = torch::zeros({3, 3});
  const std::string msg = LoadError(t);
  EXPECT_THAT(msg, HasSubstr("w.safetensors"));
  EXPECT_THAT(msg, HasSubstr("'fc.weight'"));
  EXPECT_THAT(msg, HasSubstr("[3, 3]"));
  EXPECT_THAT(msg, HasSubstr("[2, 3]"));
}

TEST(StateDictLoaderTest, ZeroDimMismatchIsAShapeError) {
  TensorMap t = GoodTensors();
  t["scale"] = torch::tensor({2.5f});
  EXPECT_THAT(LoadError(t), HasSubstr("'scale'"));
}

TEST(StateDictLoaderTest, MissingTensorIsNamed) {
  TensorMap t = GoodTensors();
  t.erase("fc.bias");
  const std::string msg = LoadError(t);
  EXPECT_THAT(msg, HasSubstr("missing"));
  EXPECT_THAT(msg, HasSubstr("fc.bias"));
}

TEST(StateDictLoaderTest, WrongDtypeIsNamedAndFloatConversionIsOptIn) {
  TensorMap t = GoodTensors();
  t["fc.weight"] = t["fc.weight"].to(torch::kFloat16);
  const std::string msg = LoadError(t);
  EXPECT_THAT(msg, HasSubstr("'fc.weight'"));
  EXPECT_THAT(msg, HasSubstr("Half"));
  StateDictLoadOptions o;
  o.convert_float = true;
  EXPECT_EQ(LoadError(t, o), "");
  TensorMap ints = GoodTensors();
  ints["count"] = ints["count"].to(torch::kFloat32);  // never converted: not a float parameter
  EXPECT_THAT(LoadError(ints, o), HasSubstr("'count'"));
}

TEST(StateDictLoaderTest, UnusedFileTensorIsAnErrorUnlessAllowed) {
  TensorMap t = GoodTensors();
  t["extra.weight"] = torch::zeros({1});
  EXPECT_THAT(LoadError(t), HasSubstr("extra.weight"));
  StateDictLoadOptions o;
  o.allow_unused = {"extra.weight"};
  EXPECT_EQ(LoadError(t, o), "");
}

TEST(StateDictLoaderTest, AliasFillsAnAbsentTiedTensor) {
  TensorMap t = GoodTensors();
  t["shared"] = t["fc.bias"];
  t.erase("fc.bias");
  StateDictLoadOptions o;
  o.aliases = {{"fc.bias", "shared"}};
  Tiny m;
  const StateDictLoadReport r = LoadStateDict(*m, t, "mem", o);
  EXPECT_EQ(r.aliased, std::vector<std::string>{"fc.bias"});
  EXPECT_FLOAT_EQ(m->fc->bias[0].item<float>(), 0.5f);
}

TEST(StateDictLoaderTest, FailedLoadLeavesTheModuleUntouched) {
  TensorMap t = GoodTensors();
  t["count"] = torch::zeros({5}, torch::kInt64);
  Tiny m;
  const torch::Tensor before = m->fc->weight.clone();
  EXPECT_THROW(LoadStateDict(*m, t, "mem"), Error);
  EXPECT_TRUE(torch::equal(before, m->fc->weight));
}

// Weights are outside input: a NaN or an infinity (a diverged run's checkpoint, a damaged or
// crafted file) is refused at load, naming the file, the tensor and how many values are bad, and
// nothing is written into the module; a 0-d parameter is checked too. A weights file that goes
// through the file reader (safetensors bytes -> tensors -> module) is refused the same way.
TEST(StateDictLoaderTest, NanOrInfiniteWeightsAreRefusedNamingTheTensor) {
  TensorMap t = GoodTensors();
  t["fc.weight"][1][2] = std::nanf("");
  t["fc.weight"][0][0] = INFINITY;
  const std::string msg = LoadError(t);
  EXPECT_THAT(msg, HasSubstr("w.safetensors"));
  EXPECT_THAT(msg, HasSubstr("tensor 'fc.weight'"));
  EXPECT_THAT(msg, HasSubstr("2 NaN or infinite value(s) of 6"));
  TensorMap scalar = GoodTensors();
  scalar["scale"] = torch::tensor(-INFINITY);
  EXPECT_THAT(LoadError(scalar), HasSubstr("tensor 'scale'"));
  Tiny m;
  const torch::Tensor before = m->fc->weight.clone();
  EXPECT_THROW(LoadStateDict(*m, t, "mem"), Error);
  EXPECT_TRUE(torch::equal(before, m->fc->weight));

  const testing::TempDir dir;
  const std::string path = dir / "nan.safetensors";
  SaveTensorFile(path, {{"fc.weight", t["fc.weight"]}, {"fc.bias", t["fc.bias"]}, {"scale", t["scale"]},
                        {"count", t["count"]}});
  EXPECT_THROW(LoadStateDictFile(*m, path), Error);
}

TEST(TensorFileTest, ReadsTheClipFixture) {
  const TensorMap t = LoadTensorFile(std::string(LCAGENT_FIXTURE_DIR) + "/clip/model.safetensors");
  EXPECT_EQ(t.size(), 62u);
  EXPECT_EQ(t.at("logit_scale").dim(), 0);
  EXPECT_NEAR(t.at("logit_scale").exp().item<float>(), 14.2857f, 1e-3);
  const TensorMap e = LoadTensorFile(std::string(LCAGENT_FIXTURE_DIR) + "/clip/expected.safetensors");
  EXPECT_EQ(e.at("text_tokens")[0][5].item<std::int64_t>(), 99);
}

}  // namespace
}  // namespace lcagent

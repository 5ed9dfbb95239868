#include "nn/optim_state.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <ATen/CPUGeneratorImpl.h>
#include <torch/torch.h>

#include "core/error.h"
#include "error_of.h"

namespace lcagent {
namespace {

using ::testing::HasSubstr;
using lcagent::testing::ErrorOf;

// Two Adam steps on a linear model's squared output.
void Steps(torch::nn::Linear& m, torch::optim::Adam& opt, int n) {
  for (int i = 0; i < n; ++i) {
    opt.zero_grad();
    m(torch::ones({2, 3})).pow(2).sum().backward();
    opt.step();
  }
}

TEST(OptimStateTest, AdamStateRoundTripsThroughNamedTensors) {
  torch::manual_seed(1);
  torch::nn::Linear a(3, 2), b(3, 2);
  {
    torch::NoGradGuard no_grad;
    for (std::size_t i = 0; i < a->parameters().size(); ++i) b->parameters()[i].copy_(a->parameters()[i]);
  }
  torch::optim::Adam oa(a->parameters(), torch::optim::AdamOptions(0.1)), ob(b->parameters(), torch::optim::AdamOptions(0.1));
  Steps(a, oa, 3);
  NamedTensors saved;
  AppendAdamState(oa, *a, "adam/", saved);
  ASSERT_EQ(saved.size(), 2u * 3u);  // weight and bias: step, exp_avg, exp_avg_sq
  TensorMap map(saved.begin(), saved.end());
  EXPECT_EQ(map.at("adam/weight/step").item<int64_t>(), 3);
  // b gets a's weights and Adam state; then both take the same steps.
  {
    torch::NoGradGuard no_grad;
    for (std::size_t i = 0; i < a->parameters().size(); ++i) b->parameters()[i].copy_(a->parameters()[i]);
  }
  RestoreAdamState(ob, *b, map, "adam/", "test");
  Steps(a, oa, 2);
  Steps(b, ob, 2);
  EXPECT_TRUE(torch::equal(a->weight, b->weight));
  EXPECT_TRUE(torch::equal(a->bias, b->bias));
}

TEST(OptimStateTest, BadStateIsAClearError) {
  torch::nn::Linear a(3, 2);
  torch::optim::Adam opt(a->parameters());
  Steps(a, opt, 1);
  NamedTensors saved;
  AppendAdamState(opt, *a, "", saved);
  TensorMap map(saved.begin(), saved.end());
  TensorMap wrong = map;
  wrong["weight/exp_avg"] = torch::zeros({2, 4});
  EXPECT_THAT(ErrorOf([&] { RestoreAdamState(opt, *a, wrong, "", "ckpt.safetensors"); }),
              ::testing::AllOf(HasSubstr("ckpt.safetensors"), HasSubstr("weight/exp_avg"), HasSubstr("[2, 4]")));
  TensorMap extra = map;
  extra["decoder.weight/step"] = torch::tensor(int64_t{1});
  EXPECT_THAT(ErrorOf([&] { RestoreAdamState(opt, *a, extra, "", "c"); }), HasSubstr("no parameter"));
  TensorMap partial = map;
  partial.erase("bias/exp_avg_sq");
  EXPECT_THAT(ErrorOf([&] { RestoreAdamState(opt, *a, partial, "", "c"); }), HasSubstr("bias/exp_avg_sq' is missing"));
}

TEST(OptimStateTest, GeneratorStateRestoresTheStream) {
  torch::Generator g = at::make_generator<at::CPUGeneratorImpl>(5);
  torch::randint(0, 100, {7}, g);
  const torch::Tensor state = GeneratorState(g);
  const torch::Tensor next = torch::randint(0, 100, {16}, g);
  torch::Generator h = at::make_generator<at::CPUGeneratorImpl>(123);
  RestoreGeneratorState(h, state, "test");
  EXPECT_TRUE(torch::equal(torch::randint(0, 100, {16}, h), next));
  EXPECT_THAT(ErrorOf([&] { RestoreGeneratorState(h, torch::zeros({3}), "ckpt"); }), HasSubstr("expected uint8"));
}

}  // namespace
}  // namespace lcagent

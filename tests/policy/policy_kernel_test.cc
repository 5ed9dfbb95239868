#include "policy/policy_kernel.h"

#include <ATen/CPUGeneratorImpl.h>
#include <gtest/gtest.h>
#include <torch/torch.h>

#include "policy/policy_data.h"

namespace lcagent::policy {
namespace {

// A network whose every parameter is moved off its initial value (the prior path and the blob
// radius start at constants), so the kernel is checked on weights like trained ones.
PolicyNet PerturbedNet(const PolicyConfig& c, uint64_t seed) {
  PolicyNet net = MakePolicyNet(c, seed);
  torch::NoGradGuard no_grad;
  torch::Generator gen = at::make_generator<at::CPUGeneratorImpl>(seed + 100);
  for (auto& p : net->parameters()) p.add_(0.1 * torch::randn(p.sizes(), gen));
  if (c.mixture_head()) {
    // Narrow components (~2 cm), so the logits are peaked.
    net->mixture_proj->bias.view({c.components, 4}).select(1, 2).add_(-2.0);
  }
  if (!c.pointer_head()) {
    net->eval();
    return net;
  }
  net->pointer_log_sigma.fill_(std::log(0.03));
  // Object scores well above the constant map, so the blobs shape the logits.
  net->uniform_logit.fill_(-3.0);
  net->pointer_prior->bias.copy_(torch::tensor({3.0f, 2.0f, 1.0f}));
  net->eval();
  return net;
}

// States of MakePickBatch, every other row holding one object under the tool.
torch::Tensor StatesWithHeld(const PolicyConfig& c, int64_t b, uint64_t seed) {
  torch::Tensor states = MakePickBatch(c, b, seed).states.clone();
  for (int64_t i = 1; i < b; i += 2) {
    const int64_t obj = (i / 2) % 3;
    states[i][12 + obj] = 1.0f;
    states[i][3 * obj + 2] = states[i][11].item<float>() - 0.03f;  // hanging under the tool
  }
  return states;
}

void ExpectKernelMatchesForward(const PolicyConfig& c, uint64_t seed) {
  PolicyNet net = PerturbedNet(c, seed);
  const PolicyKernel kernel(*net);
  const int64_t b = 24;
  torch::Generator gen = at::make_generator<at::CPUGeneratorImpl>(seed + 7);
  const torch::Tensor goals = torch::randn({b, c.goal_dim}, gen);
  const torch::Tensor states = StatesWithHeld(c, b, seed + 3);
  torch::NoGradGuard no_grad;
  const torch::Tensor want = net->forward(goals, states);
  PolicyKernel::Scratch scratch;
  std::vector<float> got;
  int peaked = 0;
  for (int64_t i = 0; i < b; ++i) {
    std::array<float, kPolicyStateSize> s{};
    for (int j = 0; j < kPolicyStateSize; ++j) s[std::size_t(j)] = states[i][j].item<float>();
    const torch::Tensor g = goals[i].contiguous();
    kernel.Logits(g.data_ptr<float>(), s, got, scratch);
    ASSERT_EQ(got.size(), std::size_t(c.grid * c.grid));
    const torch::Tensor row = torch::from_blob(got.data(), {int64_t(got.size())}, torch::kFloat32);
    const double diff = (row - want[i]).abs().max().item<double>();
    const double spread = (want[i].max() - want[i].min()).item<double>();
    peaked += spread > 1.0;
    EXPECT_LT(diff, 1e-4 * std::max(1.0, want[i].abs().max().item<double>())) << "row " << i << " seed " << seed;
    EXPECT_EQ(row.argmax().item<int64_t>(), want[i].argmax().item<int64_t>()) << "row " << i;
  }
  // Nearly constant logits would prove little.
  EXPECT_GE(peaked, b / 2) << "seed " << seed;
}

TEST(PolicyKernelTest, MatchesTheNetworkForwardWithThePointerHead) {
  const PolicyConfig c;
  for (uint64_t seed : {1u, 2u, 3u}) ExpectKernelMatchesForward(c, seed);
}

TEST(PolicyKernelTest, MatchesTheNetworkForwardWithTheFreeMapAndOtherSizes) {
  PolicyConfig c;
  c.free_map = true;
  ExpectKernelMatchesForward(c, 4);
  PolicyConfig small;
  small.width = 48, small.heads = 3, small.layers = 3, small.grid = 20, small.fourier_bands = 5, small.goal_dim = 32;
  ExpectKernelMatchesForward(small, 5);
}

TEST(PolicyKernelTest, MatchesTheNetworkForwardWithTheGridHead) {
  PolicyConfig c;
  c.head = "grid";
  for (uint64_t seed : {7u, 8u}) ExpectKernelMatchesForward(c, seed);
  PolicyConfig small = c;
  small.width = 48, small.heads = 3, small.grid = 20, small.goal_dim = 32;
  ExpectKernelMatchesForward(small, 9);
}

TEST(PolicyKernelTest, MatchesTheNetworkForwardWithTheMixtureHead) {
  PolicyConfig c;
  c.head = "mixture";
  for (uint64_t seed : {10u, 11u}) ExpectKernelMatchesForward(c, seed);
  PolicyConfig small = c;
  small.width = 48, small.heads = 3, small.grid = 20, small.goal_dim = 32, small.components = 1;
  ExpectKernelMatchesForward(small, 12);
}

TEST(PolicyKernelTest, IsACopyTheNetworkCannotChangeLater) {
  const PolicyConfig c;
  PolicyNet net = PerturbedNet(c, 6);
  const PolicyKernel kernel(*net);
  const PickBatch x = MakePickBatch(c, 1, 9);
  std::array<float, kPolicyStateSize> s{};
  for (int j = 0; j < kPolicyStateSize; ++j) s[std::size_t(j)] = x.states[0][j].item<float>();
  const torch::Tensor g = x.goals[0].contiguous();
  PolicyKernel::Scratch scratch;
  std::vector<float> before, after;
  kernel.Logits(g.data_ptr<float>(), s, before, scratch);
  {
    torch::NoGradGuard no_grad;
    for (auto& p : net->parameters()) p.add_(1.0);
  }
  kernel.Logits(g.data_ptr<float>(), s, after, scratch);
  EXPECT_EQ(before, after);
}

}  // namespace
}  // namespace lcagent::policy

#include "agent/task_buffer.h"

#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "core/error.h"
#include "nn/tensor_file.h"
#include "temp_dir.h"

namespace lcagent::agent {
namespace {

using lcagent::testing::TempDir;

Episode ThreeSteps() {
  Episode e;
  for (int t = 0; t <= 3; ++t) {
    std::array<float, kStateSize> s{};
    s[0] = static_cast<float>(t);
    e.states.push_back(s);
    e.truth.push_back({});
  }
  e.cells = {10, 11, 12};
  return e;
}

TEST(TaskBuffer, PrefixesSamplingAndRoundTrip) {
  TaskBuffer b(2);
  const int g = b.AddGoal({0.6f, 0.8f});
  EXPECT_EQ(b.AddGoal({0.6f, 0.8f}), g);
  b.AddPrefix(ThreeSteps(), 2, g);
  b.AddPrefix(ThreeSteps(), 3, g);
  EXPECT_EQ(b.size(), 5);
  EXPECT_EQ(b.prefixes(), 2);
  std::mt19937_64 rng(1);
  const BcBatch batch = b.Sample(64, rng);
  ASSERT_EQ(batch.cells.size(0), 64);
  for (int i = 0; i < 64; ++i) {
    const int64_t cell = batch.cells[i].item<int64_t>();
    EXPECT_EQ(batch.states[i][0].item<float>(), static_cast<float>(cell - 10));  // state and action stay paired
    EXPECT_FLOAT_EQ(batch.goals[i][1].item<float>(), 0.8f);
  }
  const TempDir tmp;
  const std::filesystem::path path = tmp / "buffer.safetensors";
  b.Save(path.string());
  const TaskBuffer back = TaskBuffer::Load(path.string());
  EXPECT_EQ(back.size(), 5);
  EXPECT_EQ(back.prefixes(), 2);
  std::mt19937_64 r1(9), r2(9);
  EXPECT_TRUE(torch::equal(b.Sample(16, r1).states, back.Sample(16, r2).states));
  // A truncated file is an error naming it.
  const auto size = std::filesystem::file_size(path);
  std::filesystem::resize_file(path, size - 8);
  try {
    TaskBuffer::Load(path.string());
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(path.string()), std::string::npos) << e.what();
  }
}

// With decay d, sample t of a prefix of length L is drawn with weight d^(L-1-t): for one prefix of
// 3 at d = 0.5 the cells 10, 11, 12 come in the ratio 1 : 2 : 4; the weights survive a round trip.
TEST(TaskBuffer, DecayedPrefixesFavourTheRewardedAction) {
  TaskBuffer b(2);
  const int g = b.AddGoal({0.6f, 0.8f});
  b.AddPrefix(ThreeSteps(), 3, g, 0.5);
  std::mt19937_64 rng(3);
  std::array<int, 3> n{};
  const BcBatch batch = b.Sample(7000, rng);
  for (int i = 0; i < 7000; ++i) ++n[batch.cells[i].item<int64_t>() - 10];
  EXPECT_NEAR(n[0], 1000, 100);
  EXPECT_NEAR(n[1], 2000, 130);
  EXPECT_NEAR(n[2], 4000, 130);
  const TempDir tmp;
  const std::string path = tmp / "decay.safetensors";
  b.Save(path);
  const TaskBuffer back = TaskBuffer::Load(path);
  std::mt19937_64 r1(9), r2(9);
  EXPECT_TRUE(torch::equal(b.Sample(64, r1).cells, back.Sample(64, r2).cells));
  EXPECT_THROW(b.AddPrefix(ThreeSteps(), 3, g, 0.0), Error);
  EXPECT_THROW(b.AddPrefix(ThreeSteps(), 3, g, 1.5), Error);
}

// Balanced sampling: 9 prefixes of source 1 and one of source 0 still give each source half of the
// draws, while plain sampling follows their sizes (9 : 1); sources survive a round trip.
TEST(TaskBuffer, BalancedSamplingGivesEachRewardSourceAnEqualShare) {
  TaskBuffer b(2);
  const int g = b.AddGoal({0.6f, 0.8f});
  Episode other = ThreeSteps();
  other.cells = {20, 21, 22};
  for (int i = 0; i < 9; ++i) b.AddPrefix(ThreeSteps(), 1, g, 1.0, 1);  // cell 10, source 1
  b.AddPrefix(other, 1, g, 1.0, 0);                                     // cell 20, source 0
  EXPECT_EQ(b.sources(), 2);
  auto share_of_source0 = [](const TaskBuffer& buffer, bool balance) {
    std::mt19937_64 rng(5);
    const BcBatch batch = buffer.Sample(4000, rng, balance);
    return (batch.cells == 20).sum().item<int64_t>() / 4000.0;
  };
  EXPECT_NEAR(share_of_source0(b, false), 0.1, 0.02);
  EXPECT_NEAR(share_of_source0(b, true), 0.5, 0.03);
  const TempDir tmp;
  const std::string path = tmp / "sources.safetensors";
  b.Save(path);
  EXPECT_NEAR(share_of_source0(TaskBuffer::Load(path), true), 0.5, 0.03);
}

// With a share for source 0 (the env reward), it gets that share and the sub-goals split the rest.
TEST(TaskBuffer, Source0ShareSetsTheEnvRewardsShare) {
  TaskBuffer b(2);
  const int g = b.AddGoal({0.6f, 0.8f});
  Episode env = ThreeSteps(), second = ThreeSteps();
  env.cells = {20, 21, 22};
  second.cells = {30, 31, 32};
  for (int i = 0; i < 9; ++i) b.AddPrefix(ThreeSteps(), 1, g, 1.0, 1);  // cell 10, source 1
  b.AddPrefix(second, 1, g, 1.0, 2);                                     // cell 30, source 2
  b.AddPrefix(env, 1, g, 1.0, 0);                                        // cell 20, source 0
  std::mt19937_64 rng(5);
  const BcBatch equal = b.Sample(6000, rng, true);
  EXPECT_NEAR((equal.cells == 20).sum().item<int64_t>() / 6000.0, 1.0 / 3, 0.03);
  const BcBatch half = b.Sample(6000, rng, true, 0.5);
  EXPECT_NEAR((half.cells == 20).sum().item<int64_t>() / 6000.0, 0.5, 0.03);
  EXPECT_NEAR((half.cells == 30).sum().item<int64_t>() / 6000.0, 0.25, 0.03);
  EXPECT_THROW(b.Sample(10, rng, true, 1.0), Error);
  // Without an env-reward prefix the share has nothing to apply to: sources stay equal.
  TaskBuffer no_env(2);
  const int g2 = no_env.AddGoal({0.6f, 0.8f});
  no_env.AddPrefix(ThreeSteps(), 1, g2, 1.0, 1);
  no_env.AddPrefix(second, 1, g2, 1.0, 2);
  const BcBatch sub = no_env.Sample(6000, rng, true, 0.9);
  EXPECT_NEAR((sub.cells == 30).sum().item<int64_t>() / 6000.0, 0.5, 0.03);
}

// A buffer file with a missing tensor or an impossible weight is an error naming the problem.
TEST(TaskBuffer, LoadRejectsMissingSourcesAndBadWeights) {
  TaskBuffer b(2);
  b.AddPrefix(ThreeSteps(), 3, b.AddGoal({0.6f, 0.8f}), 0.5, 1);
  const TempDir tmp;
  const std::string path = tmp / "bad.safetensors";
  b.Save(path);
  std::map<std::string, std::string> meta;
  TensorMap t = LoadTensorFile(path, &meta);
  auto write_without = [&](const std::string& skip, const TensorMap& tensors) {
    std::vector<std::pair<std::string, torch::Tensor>> kept;
    for (const auto& [name, tensor] : tensors) {
      if (name != skip) kept.emplace_back(name, tensor);
    }
    SaveTensorFile(path, kept, meta);
  };
  auto load_error = [&] {
    try {
      TaskBuffer::Load(path);
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  write_without("sources", t);
  EXPECT_NE(load_error().find("'sources' missing"), std::string::npos) << load_error();
  t["weights"] = torch::tensor({0.25f, 0.0f, 1.0f});
  write_without("", t);
  EXPECT_NE(load_error().find("invalid weight"), std::string::npos) << load_error();
}

TEST(TaskBuffer, RejectsBadInput) {
  TaskBuffer b(2);
  std::mt19937_64 rng(1);
  EXPECT_THROW(b.Sample(4, rng), Error);
  EXPECT_THROW(b.AddGoal({1.f}), Error);
  EXPECT_THROW(b.AddPrefix(ThreeSteps(), 1, 0), Error);  // no goal 0 yet
  const int g = b.AddGoal({1.f, 0.f});
  EXPECT_THROW(b.AddPrefix(ThreeSteps(), 4, g), Error);
}

}  // namespace
}  // namespace lcagent::agent

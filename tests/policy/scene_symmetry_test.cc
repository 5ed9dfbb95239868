#include "policy/scene_symmetry.h"

#include <set>
#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <torch/torch.h>

#include "core/error.h"
#include "policy/policy_config.h"
#include "policy/policy_data.h"

namespace lcagent::policy {
namespace {

const ActionGrid kGrid{32, 0.17};

// Every D4 element maps the grid onto itself one to one, and the eight are different maps.
TEST(SceneSymmetryTest, EachElementPermutesTheCells) {
  std::set<std::vector<int>> maps;
  for (int e = 0; e < 8; ++e) {
    std::vector<int> image;
    std::set<int> seen;
    for (int cell = 0; cell < kGrid.cells(); ++cell) {
      const int to = TransformCell(kGrid, cell, SceneTransform{e, 0, 0});
      ASSERT_GE(to, 0) << "element " << e << " cell " << cell;
      seen.insert(to);
      image.push_back(to);
    }
    EXPECT_EQ(int(seen.size()), kGrid.cells()) << "element " << e;
    maps.insert(image);
  }
  EXPECT_EQ(maps.size(), 8u);
  EXPECT_EQ(TransformCell(kGrid, 5, SceneTransform{}), 5);
}

// A transform is an isometry, and a cell centre goes where the point does.
TEST(SceneSymmetryTest, PointsAndCellsMoveAlike) {
  const double p = kGrid.pitch();
  for (int e = 0; e < 8; ++e) {
    const SceneTransform t{e, 2, -3};
    const auto a = t.Apply(0.03, -0.05, p), b = t.Apply(-0.07, 0.02, p);
    EXPECT_NEAR(std::hypot(a[0] - b[0], a[1] - b[1]), std::hypot(0.10, 0.07), 1e-12);
    const int cell = kGrid.CellOf(0.031, -0.052);
    const auto centre = kGrid.CenterOf(cell);
    const auto moved = t.Apply(centre[0], centre[1], p);
    EXPECT_EQ(TransformCell(kGrid, cell, t), kGrid.CellOf(moved[0], moved[1]));
  }
  // Off the grid: a shift past the border.
  EXPECT_EQ(TransformCell(kGrid, kGrid.CellOf(0.165, 0.0), SceneTransform{0, 1, 0}), -1);
}

// The batch: the label keeps its place relative to the objects (the target cube stays under its
// action), z and the held one-hot stay, and the same rng gives the same batch.
TEST(SceneSymmetryTest, AugmentBatchKeepsTheTaskAndRepeats) {
  PolicyConfig c;
  const PickBatch batch = MakePickBatch(c, 500, 3);
  const SceneAugment augment{true, 4};
  torch::Tensor s1 = batch.states.clone(), c1 = batch.cells.clone(), s2 = batch.states.clone(), c2 = batch.cells.clone();
  std::mt19937_64 r1(9), r2(9);
  AugmentBatch(s1, c1, kGrid, augment, r1);
  AugmentBatch(s2, c2, kGrid, augment, r2);
  EXPECT_TRUE(torch::equal(s1, s2));
  EXPECT_TRUE(torch::equal(c1, c2));
  EXPECT_FALSE(torch::equal(s1, batch.states));
  for (int k : {2, 5, 8, 11, 12, 13, 14}) EXPECT_TRUE(torch::equal(s1.select(1, k), batch.states.select(1, k))) << k;
  EXPECT_GE(c1.min().item<int64_t>(), 0);
  EXPECT_LT(c1.max().item<int64_t>(), kGrid.cells());
  // The target (red or blue, whichever the goal names) stays within one cell of the label.
  const auto pick_red = (batch.goals - PickGoals(c.goal_dim)[0]).abs().sum(1) < 1e-6;
  const auto x = torch::where(pick_red, s1.select(1, 0), s1.select(1, 6)), y = torch::where(pick_red, s1.select(1, 1), s1.select(1, 7));
  int near = 0;
  for (int64_t i = 0; i < 500; ++i) {
    near += kGrid.CellDistance(int(c1[i].item<int64_t>()), kGrid.CellOf(x[i].item<float>(), y[i].item<float>())) <= 1;
  }
  EXPECT_EQ(near, 500);
  // Nothing asked: nothing changes and the rng is not drawn.
  torch::Tensor s3 = batch.states.clone(), c3 = batch.cells.clone();
  std::mt19937_64 r3(9), untouched(9);
  AugmentBatch(s3, c3, kGrid, SceneAugment{}, r3);
  EXPECT_TRUE(torch::equal(s3, batch.states));
  EXPECT_EQ(r3(), untouched());
}

TEST(SceneSymmetryTest, RejectsBadInput) {
  torch::Tensor s = torch::zeros({4, 14}), c = torch::zeros({4}, torch::kInt64);
  std::mt19937_64 rng(1);
  EXPECT_THROW(AugmentBatch(s, c, kGrid, SceneAugment{true, 0}, rng), Error);
  torch::Tensor s2 = torch::zeros({4, kPolicyStateSize});
  EXPECT_THROW(AugmentBatch(s2, c, kGrid, SceneAugment{false, -1}, rng), Error);
}

}  // namespace
}  // namespace lcagent::policy

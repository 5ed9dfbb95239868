// Synthetic policy data for the tests: random scenes and "pick X" goals.
#pragma once

#include <array>
#include <cstdint>

#include <ATen/CPUGeneratorImpl.h>
#include <torch/torch.h>

#include "policy/action_grid.h"
#include "policy/policy_net.h"

namespace lcagent::policy {

// A batch of (goal, state, target cell).
struct PickBatch {
  torch::Tensor goals;   // [B, goal_dim]
  torch::Tensor states;  // [B, 15]
  torch::Tensor cells;   // int64 [B]
};

// Two fixed random unit goal vectors: row 0 means "pick red", row 1 "pick blue".
inline torch::Tensor PickGoals(int goal_dim) {
  torch::Generator gen = at::make_generator<at::CPUGeneratorImpl>(12345);
  const torch::Tensor g = torch::randn({2, goal_dim}, gen);
  return g / g.norm(2, 1, true);
}

// Random states (three cubes uniform in the workspace at z 0.025, the end-effector anywhere above,
// nothing held), a random goal of the two, and the cell of the target cube's xy.
inline PickBatch MakePickBatch(const PolicyConfig& c, int64_t b, uint64_t seed) {
  torch::Generator gen = at::make_generator<at::CPUGeneratorImpl>(seed);
  const double h = c.workspace_half;
  torch::Tensor states = torch::zeros({b, kPolicyStateSize});
  for (int obj = 0; obj < 4; ++obj) {
    states.narrow(1, 3 * obj, 2).copy_((torch::rand({b, 2}, gen) * 2 - 1) * h);
    states.narrow(1, 3 * obj + 2, 1).fill_(0.025);
  }
  states.narrow(1, 11, 1).copy_(0.05 + 0.25 * torch::rand({b, 1}, gen));
  const torch::Tensor which = torch::randint(0, 2, {b}, gen, torch::kInt64);
  const ActionGrid grid{c.grid, h};
  torch::Tensor cells = torch::empty({b}, torch::kInt64);
  const auto s = states.accessor<float, 2>();
  const auto w = which.accessor<int64_t, 1>();
  auto out = cells.accessor<int64_t, 1>();
  for (int64_t i = 0; i < b; ++i) {
    const int obj = w[i] == 0 ? 0 : 2;  // red or blue
    out[i] = grid.CellOf(s[i][3 * obj], s[i][3 * obj + 1]);
  }
  return {PickGoals(c.goal_dim).index_select(0, which), states, cells};
}

}  // namespace lcagent::policy

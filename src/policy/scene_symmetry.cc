#include "policy/scene_symmetry.h"

#include <cmath>
#include <string>
#include <utility>

#include <torch/torch.h>

#include "core/error.h"
#include "policy/policy_config.h"

namespace lcagent::policy {

std::array<double, 2> SceneTransform::Apply(double x, double y, double pitch) const {
  if (element & 1) x = -x;
  if (element & 2) y = -y;
  if (element & 4) std::swap(x, y);
  return {x + shift_x * pitch, y + shift_y * pitch};
}

int TransformCell(const ActionGrid& grid, int cell, const SceneTransform& t) {
  const std::array<double, 2> c = grid.CenterOf(cell);
  const std::array<double, 2> p = t.Apply(c[0], c[1], grid.pitch());
  // Centres map onto centres; half a pitch of slack absorbs the rounding of the sums.
  if (!(std::abs(p[0]) < grid.half && std::abs(p[1]) < grid.half)) return -1;
  return grid.CellOf(p[0], p[1]);
}

void AugmentBatch(torch::Tensor& states, torch::Tensor& cells, const ActionGrid& grid, const SceneAugment& augment,
                  std::mt19937_64& rng) {
  if (augment.shift_cells < 0) throw Error("BC augmentation: shift_cells must not be negative");
  if (!augment.any()) return;
  if (states.dim() != 2 || states.size(1) != kPolicyStateSize || states.scalar_type() != torch::kFloat32 ||
      !states.is_contiguous() || cells.dim() != 1 || cells.size(0) != states.size(0) ||
      cells.scalar_type() != torch::kInt64) {
    throw Error("BC augmentation: needs contiguous float states [B, " + std::to_string(kPolicyStateSize) +
                "] and int64 cells [B]");
  }
  auto s = states.accessor<float, 2>();
  auto c = cells.accessor<int64_t, 1>();
  const int m = augment.shift_cells;
  std::uniform_int_distribution<int> element(0, augment.symmetries ? 7 : 0), shift(-m, m);
  for (int64_t i = 0; i < states.size(0); ++i) {
    SceneTransform t;
    t.element = element(rng);
    t.shift_x = shift(rng);
    t.shift_y = shift(rng);
    int cell = TransformCell(grid, static_cast<int>(c[i]), t);
    if (cell < 0) {
      t.shift_x = t.shift_y = 0;
      cell = TransformCell(grid, static_cast<int>(c[i]), t);
    }
    for (int k : {0, 3, 6, 9}) {  // red, green, blue, effector
      const std::array<double, 2> p = t.Apply(s[i][k], s[i][k + 1], grid.pitch());
      s[i][k] = static_cast<float>(p[0]);
      s[i][k + 1] = static_cast<float>(p[1]);
    }
    c[i] = cell;
  }
}

}  // namespace lcagent::policy

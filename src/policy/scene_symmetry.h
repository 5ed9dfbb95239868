// The stacking scene's symmetries, used to augment BC's minibatches.
//
// The basket is a square centred at the origin, the objects spawn in a square centred there too,
// the tool moves straight down and up, and every sub-goal is about objects relative to each other.
// So rotating or reflecting the whole scene about the basket's centre (the 8 elements of the
// dihedral group D4) turns every episode into another valid episode, with the action turned the
// same way; and away from the walls so does shifting everything by whole cells. A policy that
// learns from such copies learns that "the action moves with the objects" (what makes a head
// without an object prior generalise over positions: docs/paper-regime.md) without any structure
// in its output naming an object.
//
// The transforms act on the xy of the four positions of the state vector (red, green, blue, the
// end-effector; layout in policy_net.h) and on the action's cell; z and the held one-hot are
// unchanged. The grid's cell centres are symmetric about the origin, so D4 maps cells to cells
// exactly, and a shift by whole cells does too.
#pragma once

#include <array>
#include <cstdint>
#include <random>

#include <torch/types.h>

#include "policy/action_grid.h"

namespace lcagent::policy {

// What BC's augmentation applies to each sample of a minibatch.
struct SceneAugment {
  bool symmetries = false;  // one of D4's 8 elements, uniformly
  int shift_cells = 0;      // then a shift of up to this many cells along x and along y, uniformly
  bool any() const { return symmetries || shift_cells > 0; }
};

// One transform: D4 element `element` (bit 0 negates x, bit 1 negates y, bit 2 then swaps x and
// y; 0 is the identity), then a shift by (shift_x, shift_y) cells.
struct SceneTransform {
  int element = 0;
  int shift_x = 0, shift_y = 0;

  // The image of the point (x, y) on a grid of pitch `pitch` (metres).
  std::array<double, 2> Apply(double x, double y, double pitch) const;
};

// The image of `cell` under `t`, or -1 when it falls outside the grid.
int TransformCell(const ActionGrid& grid, int cell, const SceneTransform& t);

// Applies one random transform per row, drawn from `rng`, to states (float [B, 15]) and cells
// (int64 [B]) in place. A shift that would carry the row's action off the grid is dropped for that
// row (its D4 element stays). Throws lcagent::Error on tensors of the wrong shape or type, or a
// negative shift. Deterministic given the rng's state.
void AugmentBatch(torch::Tensor& states, torch::Tensor& cells, const ActionGrid& grid, const SceneAugment& augment,
                  std::mt19937_64& rng);

}  // namespace lcagent::policy

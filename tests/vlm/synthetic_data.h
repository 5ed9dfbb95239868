// A tiny synthetic VLM dataset for tests: coloured squares drawn into two views.
#pragma once

#include <random>
#include <string>
#include <vector>

#include <torch/torch.h>

#include "core/caption.h"
#include "vlm/vlm_dataset.h"

namespace lcagent::vlm {

// N samples of two `side` x `side` views on a grey background. Captions are six of the paper's
// sentences, with synthetic meanings: caption k < 3 is true when view 0 shows a square of colour k
// (red, green, blue), caption 3 + k when view 1 does. Each view shows one square of a random
// colour, or none (probability 1/4), at a random position: labels need both views and the text,
// and at most two captions are true at once, as in the stacking scenes. `states` [N, 6] holds, per
// view, (square present, its left edge / side, its top edge / side): what the state loss regresses.
inline VlmDataset SyntheticSquares(int n, int side, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> colour(-1, 2);
  const int sq = side / 4;
  std::uniform_int_distribution<int> pos(0, side - sq);
  VlmDataset d;
  for (int i = 0; i < 6; ++i) d.captions.push_back(CaptionText(AllCaptions()[static_cast<std::size_t>(i)]));
  d.images = torch::full({n, 2, side, side, 3}, 128, torch::kUInt8);
  d.labels = torch::zeros({n, 6}, torch::kUInt8);
  d.states = torch::zeros({n, 6}, torch::kFloat32);
  auto img = d.images.accessor<uint8_t, 5>();
  auto lab = d.labels.accessor<uint8_t, 2>();
  auto st = d.states.accessor<float, 2>();
  for (int s = 0; s < n; ++s) {
    for (int v = 0; v < 2; ++v) {
      const int k = colour(rng);
      if (k < 0) continue;
      lab[s][3 * v + k] = 1;
      const int x0 = pos(rng), y0 = pos(rng);
      st[s][3 * v] = 1.0f, st[s][3 * v + 1] = float(x0) / float(side), st[s][3 * v + 2] = float(y0) / float(side);
      for (int y = y0; y < y0 + sq; ++y)
        for (int x = x0; x < x0 + sq; ++x)
          for (int ch = 0; ch < 3; ++ch) img[s][v][y][x][ch] = ch == k ? 230 : 20;
    }
  }
  return d;
}

}  // namespace lcagent::vlm

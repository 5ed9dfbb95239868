// The policy's discrete action space: a K x K grid over the square action workspace.
//
// Cells are numbered row-major, col along x, row along y:
//   cell = row * k + col,   col = floor((x + half) / (2 half / k)),   row likewise from y,
// so cell 0 is the (-x, -y) corner and cell k*k - 1 the (+x, +y) corner. A cell's action is its
// centre; the grid pitch is 2 half / k (0.34 m / 32 = 10.6 mm by default, about the tool radius).
// No torch here: the env and the agent map (x, y) <-> cell with this alone.
#pragma once

#include <array>

namespace lcagent::policy {

// A K x K grid over the square action workspace [-half, half]^2; cell = row * k + col, col along x, row along y.
struct ActionGrid {
  int k = 32;          // cells per side
  double half = 0.17;  // half side of the workspace in metres

  // Number of cells, k * k.
  int cells() const;
  // Side of one cell in metres, 2 half / k.
  double pitch() const;
  // The cell containing (x, y); points outside the workspace are clamped into the border cells.
  int CellOf(double x, double y) const;
  // The (x, y) centre of a cell; throws lcagent::Error for a cell outside [0, cells()).
  std::array<double, 2> CenterOf(int cell) const;
  // Chebyshev distance in cells between two cells (max of |drow|, |dcol|); throws on a cell out of range.
  int CellDistance(int a, int b) const;
};

}  // namespace lcagent::policy

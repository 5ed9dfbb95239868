#include "policy/action_grid.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <string>

#include "core/error.h"

namespace lcagent::policy {
namespace {

void CheckCell(const ActionGrid& g, int cell) {
  if (g.k <= 0) throw Error("action grid: k must be positive, got " + std::to_string(g.k));
  if (cell < 0 || cell >= g.cells()) {
    throw Error("action grid: cell " + std::to_string(cell) + " is outside [0, " + std::to_string(g.cells()) +
                ") of the " + std::to_string(g.k) + " x " + std::to_string(g.k) + " grid");
  }
}

// Index along one axis: floor((v + half) / pitch), clamped to [0, k - 1] (NaN -> 0).
int AxisIndex(const ActionGrid& g, double v) {
  const double f = std::floor((v + g.half) / g.pitch());
  if (!(f >= 0.0)) return 0;
  return f >= double(g.k - 1) ? g.k - 1 : static_cast<int>(f);
}

}  // namespace

int ActionGrid::cells() const { return k * k; }

double ActionGrid::pitch() const { return 2.0 * half / double(k); }

int ActionGrid::CellOf(double x, double y) const { return AxisIndex(*this, y) * k + AxisIndex(*this, x); }

std::array<double, 2> ActionGrid::CenterOf(int cell) const {
  CheckCell(*this, cell);
  const int row = cell / k, col = cell % k;
  return {-half + (double(col) + 0.5) * pitch(), -half + (double(row) + 0.5) * pitch()};
}

int ActionGrid::CellDistance(int a, int b) const {
  CheckCell(*this, a);
  CheckCell(*this, b);
  return std::max(std::abs(a / k - b / k), std::abs(a % k - b % k));
}

}  // namespace lcagent::policy

#include "policy/action_grid.h"

#include <cmath>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "core/error.h"

namespace lcagent::policy {
namespace {

using ::testing::HasSubstr;

TEST(ActionGridTest, CentreRoundTripsThroughEveryCell) {
  const ActionGrid g;  // 32 x 32 over [-0.17, 0.17]^2
  ASSERT_EQ(g.cells(), 1024);
  for (int cell = 0; cell < g.cells(); ++cell) {
    const auto c = g.CenterOf(cell);
    EXPECT_EQ(g.CellOf(c[0], c[1]), cell);
    EXPECT_LE(std::abs(c[0]), g.half);
    EXPECT_LE(std::abs(c[1]), g.half);
  }
}

TEST(ActionGridTest, LayoutIsRowMajorWithColAlongX) {
  const ActionGrid g{4, 0.2};  // pitch 0.1
  EXPECT_EQ(g.CellOf(-0.19, -0.19), 0);
  EXPECT_EQ(g.CellOf(0.19, -0.19), 3);    // last col, first row
  EXPECT_EQ(g.CellOf(-0.19, 0.19), 12);   // first col, last row
  EXPECT_EQ(g.CellOf(0.05, -0.05), 1 * 4 + 2);
  const auto c = g.CenterOf(1 * 4 + 2);
  EXPECT_NEAR(c[0], 0.05, 1e-12);
  EXPECT_NEAR(c[1], -0.05, 1e-12);
  EXPECT_DOUBLE_EQ(g.pitch(), 0.1);
}

TEST(ActionGridTest, ClampsOutsidePointsIntoBorderCells) {
  const ActionGrid g{4, 0.2};
  EXPECT_EQ(g.CellOf(-5.0, -5.0), 0);
  EXPECT_EQ(g.CellOf(5.0, 5.0), 15);
  EXPECT_EQ(g.CellOf(0.2, 0.0), g.CellOf(0.199, 0.0));  // the +half edge belongs to the last cell
  EXPECT_EQ(g.CellOf(5.0, -0.05), 1 * 4 + 3);
  EXPECT_EQ(g.CellOf(-0.05, -7.0), 0 * 4 + 1);
  EXPECT_EQ(g.CellOf(std::nan(""), 0.15), 3 * 4 + 0);
}

TEST(ActionGridTest, CellOutOfRangeThrows) {
  const ActionGrid g{4, 0.2};
  EXPECT_THROW(g.CenterOf(-1), Error);
  try {
    g.CenterOf(16);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("cell 16"));
  }
}

TEST(ActionGridTest, CellDistanceIsChebyshev) {
  const ActionGrid g{4, 0.2};
  EXPECT_EQ(g.CellDistance(0, 0), 0);
  EXPECT_EQ(g.CellDistance(0, 5), 1);
  EXPECT_EQ(g.CellDistance(0, 3), 3);  // same row: no wrap-around
  EXPECT_EQ(g.CellDistance(3, 4), 3);  // end of row 0 vs start of row 1
  EXPECT_THROW(g.CellDistance(0, 16), Error);
}

}  // namespace
}  // namespace lcagent::policy

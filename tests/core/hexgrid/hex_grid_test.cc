#include "core/hexgrid/hex_grid.h"

#include <limits>
#include <random>
#include <set>
#include <utility>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace fleetmap {
namespace {

class HexGridTest : public ::testing::TestWithParam<double> {
 protected:
  HexGrid grid_{GetParam()};
};

TEST_P(HexGridTest, CellCenterMapsBackToItsCell) {
  for (int q = -20; q <= 20; ++q) {
    for (int r = -20; r <= 20; ++r) {
      EXPECT_EQ(grid_.PointToCell(grid_.CellCenter({q, r})), (HexCell{q, r}));
    }
  }
}

TEST_P(HexGridTest, PointGoesToNearestCenter) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> coord(-50.0 * GetParam(), 50.0 * GetParam());
  for (int i = 0; i < 5000; ++i) {
    const Eigen::Vector2d p(coord(rng), coord(rng));
    const HexCell cell = grid_.PointToCell(p);
    const double own = (grid_.CellCenter(cell) - p).norm();
    EXPECT_LE(own, GetParam() * (1.0 + 1e-12));  // inside the circumcircle
    for (const HexCell& n : HexGrid::Neighbors(cell)) {
      EXPECT_LE(own, (grid_.CellCenter(n) - p).norm() + 1e-9);
    }
  }
}

TEST_P(HexGridTest, NeighborsAreAtDistanceOneAndAdjacent) {
  const HexCell c{3, -5};
  std::set<HexCell> distinct;
  for (const HexCell& n : HexGrid::Neighbors(c)) {
    EXPECT_EQ(HexGrid::Distance(c, n), 1);
    EXPECT_NEAR((grid_.CellCenter(n) - grid_.CellCenter(c)).norm(), std::sqrt(3.0) * GetParam(),
                1e-9);
    distinct.insert(n);
  }
  EXPECT_EQ(distinct.size(), 6u);
}

TEST_P(HexGridTest, PolygonVerticesAreAtSideLengthAndShared) {
  const HexCell c{-2, 7};
  const auto polygon = grid_.CellPolygon(c);
  for (int i = 0; i < 6; ++i) {
    EXPECT_NEAR((polygon[i] - grid_.CellCenter(c)).norm(), GetParam(), 1e-9);
    EXPECT_NEAR((polygon[i] - polygon[(i + 1) % 6]).norm(), GetParam(), 1e-9);
  }
  // Vertex 1 (at 90 degrees) is the top vertex, shared with the cells above.
  EXPECT_NEAR(polygon[1].x(), grid_.CellCenter(c).x(), 1e-9);
  EXPECT_NEAR(polygon[1].y(), grid_.CellCenter(c).y() + GetParam(), 1e-9);
}

TEST_P(HexGridTest, CellArea) {
  EXPECT_NEAR(grid_.CellArea(), 1.5 * std::sqrt(3.0) * GetParam() * GetParam(), 1e-12);
}

// Points on a shared edge or vertex go to one of the cells sharing it; a point
// nudged a micrometre towards a cell goes to that cell, near the origin and at
// 10^6 m from it.
TEST_P(HexGridTest, EdgesAndVerticesAreConsistentNearAndFarFromOrigin) {
  for (const double far : {0.0, 1e6, -1e6}) {
    const HexCell base = grid_.PointToCell(far, -far);
    const Eigen::Vector2d center = grid_.CellCenter(base);
    const auto polygon = grid_.CellPolygon(base);
    const auto neighbors = HexGrid::Neighbors(base);
    for (int i = 0; i < 6; ++i) {
      const Eigen::Vector2d vertex = polygon[i];
      const Eigen::Vector2d edge_mid = 0.5 * (polygon[i] + polygon[(i + 1) % 6]);
      for (const Eigen::Vector2d& p : {vertex, edge_mid}) {
        const HexCell cell = grid_.PointToCell(p);
        EXPECT_LE(HexGrid::Distance(cell, base), 1) << "far " << far;
        // Equidistant (within rounding) from the chosen centre and base's.
        EXPECT_NEAR((grid_.CellCenter(cell) - p).norm(), (center - p).norm(), 1e-6);
        const Eigen::Vector2d inward = p + 1e-6 * (center - p).normalized();
        EXPECT_EQ(grid_.PointToCell(inward), base) << "far " << far << " i " << i;
      }
      // The edge midpoint between base and neighbour is at the middle of their
      // centres; nudged towards the neighbour it lands there.
      const Eigen::Vector2d mid = 0.5 * (center + grid_.CellCenter(neighbors[i]));
      const Eigen::Vector2d towards =
          mid + 1e-6 * (grid_.CellCenter(neighbors[i]) - mid).normalized();
      EXPECT_EQ(grid_.PointToCell(towards), neighbors[i]) << "far " << far;
    }
  }
}

// Moving a point by a whole number of cells moves its cell by the same
// number, also 10^6 m away from the origin.
TEST_P(HexGridTest, TranslationByWholeCellsIsConsistentFarFromOrigin) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> coord(-3.0 * GetParam(), 3.0 * GetParam());
  for (const HexCell offset : {HexCell{0, 0}, HexCell{577350, -1}, HexCell{-288675, 666666}}) {
    const Eigen::Vector2d shift = grid_.CellCenter(offset);
    for (int i = 0; i < 2000; ++i) {
      const Eigen::Vector2d p(coord(rng), coord(rng));
      const HexCell cell = grid_.PointToCell(p);
      // Skip points within a micrometre of an edge: rounding of the far
      // coordinates may legitimately pick the other side.
      const double own = (grid_.CellCenter(cell) - p).norm();
      bool near_edge = false;
      for (const HexCell& n : HexGrid::Neighbors(cell)) {
        near_edge |= (grid_.CellCenter(n) - p).norm() - own < 1e-6;
      }
      if (near_edge) continue;
      const HexCell moved = grid_.PointToCell(p + shift);
      EXPECT_EQ(moved, (HexCell{cell.q + offset.q, cell.r + offset.r}));
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Sides, HexGridTest, ::testing::Values(0.5, 1.0, 2.0, 0.137));

TEST(HexCellKeyTest, RoundTripsNegativeAndLargeCoordinates) {
  for (const HexCell c : {HexCell{0, 0}, HexCell{-1, 1}, HexCell{2147483647, -2147483647 - 1},
                          HexCell{-123456, 654321}}) {
    EXPECT_EQ(CellFromKey(CellKey(c)), c);
  }
  EXPECT_NE(CellKey({1, 0}), CellKey({0, 1}));
  EXPECT_NE(CellKey({-1, 0}), CellKey({0, -1}));
}

// Beyond +-2^29 in fractional axial coordinates (and for NaN) a point gets a
// cell on that bound, the same for every such point, instead of an undefined
// conversion; just inside the bound rounding is still exact.
TEST(HexGridTest, HugeAndNanCoordinatesAreClamped) {
  const HexGrid grid(1.0);
  const HexCell clamped = HexGrid::RoundAxial(536870912.0, 536870912.0);
  EXPECT_EQ(clamped, (HexCell{536870912, 536870912}));
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  for (const auto& [x, y] : {std::pair{1e300, 0.0}, std::pair{-1e300, 5.0}, std::pair{0.0, -inf},
                             std::pair{nan, 1.0}, std::pair{2.0, nan}, std::pair{1e12, 1e12}}) {
    EXPECT_EQ(grid.PointToCell(x, y), clamped) << x << ", " << y;
  }
  EXPECT_EQ(HexGrid::RoundAxial(536870911.0, -3.0), (HexCell{536870911, -3}));
  EXPECT_EQ(HexGrid::RoundAxial(-536870911.2, 2.1), (HexCell{-536870911, 2}));
}

TEST(HexGridDeathTest, RejectsNonPositiveSide) {
  EXPECT_DEATH(HexGrid(0.0), "hex side");
  EXPECT_DEATH(HexGrid(-1.0), "hex side");
}

}  // namespace
}  // namespace fleetmap

#include "core/hexgrid/hex_overlap.h"

#include <map>
#include <numbers>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "core/hexgrid/cell_mover.h"

namespace fleetmap {
namespace {

std::vector<Eigen::Vector2d> Square(double x0, double y0, double side) {
  return {{x0, y0}, {x0 + side, y0}, {x0 + side, y0 + side}, {x0, y0 + side}};
}

TEST(ConvexIntersectionAreaTest, SquaresHexagonsAndDisjointPolygons) {
  EXPECT_NEAR(ConvexIntersectionArea(Square(0, 0, 1), Square(0.5, 0, 1)), 0.5, 1e-15);
  EXPECT_NEAR(ConvexIntersectionArea(Square(0, 0, 2), Square(0.5, 0.5, 1)), 1.0, 1e-15);
  EXPECT_EQ(ConvexIntersectionArea(Square(0, 0, 1), Square(3, 0, 1)), 0.0);
  EXPECT_NEAR(ConvexIntersectionArea(Square(0, 0, 1), Square(1, 0, 1)), 0.0, 1e-15);  // an edge
  const HexGrid grid(0.7);
  const auto a = grid.CellPolygon({2, -1});
  EXPECT_NEAR(ConvexIntersectionArea(a, a), grid.CellArea(), 1e-12);
  const auto b = grid.CellPolygon({3, -1});  // a neighbour: one common edge
  EXPECT_NEAR(ConvexIntersectionArea(a, b), 0.0, 1e-12);
}

TEST(AreaSharerTest, IdentityAndGridSymmetriesKeepEveryHexagonWhole) {
  const HexGrid grid(1.0);
  const Eigen::Vector2d c = grid.CellCenter({1, 2});
  // A sixth of a turn about a hexagon centre maps the grid onto itself.
  const Rigid2d turn =
      Rigid2d(0.0, c) * Rigid2d(std::numbers::pi / 3.0, Eigen::Vector2d::Zero()) * Rigid2d(0.0, -c);
  for (const Rigid2d& t : {Rigid2d::Identity(), Rigid2d(0.0, grid.CellCenter({3, -2})), turn}) {
    const AreaSharer sharer(grid, t);
    for (int q = -3; q <= 3; ++q) {
      for (int r = -3; r <= 3; ++r) {
        const AreaShares shares = sharer.Shares({q, r});
        ASSERT_EQ(shares.size(), 1u) << q << " " << r;
        EXPECT_EQ(shares[0].cell, CellMover(grid, t).Land(grid.CellCenter({q, r})));
        EXPECT_EQ(shares[0].fraction, 1.0);
      }
    }
  }
}

// The shares against a Monte Carlo estimate: points drawn uniformly in the
// source hexagon, moved, and binned by the nearest centre.
TEST(AreaSharerTest, SharesAreTheAreaFractionsUnderRandomMoves) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> angle(-std::numbers::pi, std::numbers::pi);
  std::uniform_real_distribution<double> shift(-20.0, 20.0);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  const HexGrid grid(0.5);
  for (int trial = 0; trial < 20; ++trial) {
    const Rigid2d t(angle(rng), Eigen::Vector2d(shift(rng), shift(rng)));
    const HexCell source{trial - 10, 3 - trial};
    const AreaShares shares = AreaSharer(grid, t).Shares(source);
    ASSERT_GE(shares.size(), 2u);
    ASSERT_LE(shares.size(), 7u);
    EXPECT_EQ(shares[0].cell, CellMover(grid, t).Land(grid.CellCenter(source)));
    double sum = 0.0;
    for (const AreaShare& s : shares) sum += s.fraction;
    EXPECT_NEAR(sum, 1.0, 1e-12);

    std::map<HexCell, int> hits;
    int drawn = 0;
    const Eigen::Vector2d center = grid.CellCenter(source);
    while (drawn < 40000) {
      const Eigen::Vector2d p = center + Eigen::Vector2d(unit(rng), unit(rng));
      if (grid.PointToCell(p) != source) continue;
      ++hits[grid.PointToCell(t * p)];
      ++drawn;
    }
    for (const AreaShare& s : shares) {
      EXPECT_NEAR(s.fraction, hits[s.cell] / static_cast<double>(drawn), 0.01)
          << "trial " << trial << " cell " << s.cell.q << "," << s.cell.r;
      hits.erase(s.cell);
    }
    for (const auto& [cell, n] : hits) {
      EXPECT_LT(n / static_cast<double>(drawn), 0.002) << "cell missing from the shares";
    }
  }
}

}  // namespace
}  // namespace fleetmap

#include "core/hexgrid/cell_mover.h"

#include <numbers>
#include <random>

#include <gtest/gtest.h>

#include "tests/testing/test_maps.h"

namespace fleetmap {
namespace {

// The folded affine map lands points where the transform followed by
// PointToCell does, except within rounding of an edge (none of these random
// points is that close).
TEST(CellMoverTest, LandsWhereTransformThenPointToCellDoes) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> coord(-300.0, 300.0);
  int compared = 0;
  for (const double side : {0.25, 1.0, 2.5}) {
    const HexGrid grid(side);
    for (int t = 0; t < 20; ++t) {
      const Rigid2d transform = testing::RandomRigid(rng, 500.0);
      const CellMover mover(grid, transform);
      for (int i = 0; i < 500; ++i) {
        const Eigen::Vector2d p(coord(rng), coord(rng));
        const Eigen::Vector2d moved = transform * p;
        // Skip points within 1e-9 sides of an edge: the two roundings may
        // differ there by design.
        const HexCell cell = grid.PointToCell(moved);
        const double own = (grid.CellCenter(cell) - moved).norm();
        bool near_edge = false;
        for (const HexCell& n : HexGrid::Neighbors(cell)) {
          near_edge |= (grid.CellCenter(n) - moved).norm() - own < 1e-9 * side;
        }
        if (near_edge) continue;
        EXPECT_EQ(mover.Land(p), cell) << "side " << side << " point " << p.transpose();
        ++compared;
      }
    }
  }
  EXPECT_GT(compared, 29000);
}

// Grid symmetries move centres onto centres exactly: whole-cell shifts and
// rotations by multiples of 60 degrees about a centre.
TEST(CellMoverTest, GridSymmetriesMoveCentresOntoCentres) {
  const HexGrid grid(0.7);
  for (int k = 0; k < 6; ++k) {
    const Rigid2d transform(k * std::numbers::pi / 3, grid.CellCenter({5, -9}));
    const CellMover mover(grid, transform);
    for (int q = -30; q <= 30; ++q) {
      for (int r = -30; r <= 30; ++r) {
        const Eigen::Vector2d centre = grid.CellCenter({q, r});
        EXPECT_EQ(mover.Land(centre), grid.PointToCell(transform * centre));
      }
    }
  }
}

TEST(CellMoverTest, IdentityKeepsEveryCentre) {
  const HexGrid grid(1.3);
  const CellMover mover(grid, Rigid2d::Identity());
  for (int q = -1000; q <= 1000; q += 37) {
    for (int r = -1000; r <= 1000; r += 41) {
      EXPECT_EQ(mover.Land(grid.CellCenter({q, r})), (HexCell{q, r}));
    }
  }
}

}  // namespace
}  // namespace fleetmap

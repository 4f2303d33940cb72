#include "core/occupancy/voxel_grid.h"

#include <random>
#include <set>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace fleetmap::occupancy {
namespace {

// The cells a ray visits, by walking it in steps far below the cell size.
std::vector<std::int64_t> Walk(const VoxelGrid& g, const Eigen::Vector3d& from,
                               const Eigen::Vector3d& dir) {
  std::vector<std::int64_t> out;
  const Eigen::Vector3d d = dir.normalized();
  const double step = g.cell_m() * 1e-4;
  const double length = (g.nx() + g.ny() + g.nz()) * g.cell_m() * 2.0;
  for (double t = 0.0; t < length; t += step) {
    const Eigen::Vector3i c = g.CellOf(from + t * d);
    if (!g.Contains(c)) {
      if (!out.empty()) break;  // left the box
      continue;                 // not yet in it
    }
    const std::int64_t i = g.Index(c.x(), c.y(), c.z());
    if (out.empty() || out.back() != i) out.push_back(i);
  }
  return out;
}

TEST(VoxelGridTest, TraceRayVisitsTheCellsAWalkAlongTheRayVisits) {
  const VoxelGrid g(Eigen::Vector3d(-10.0, -5.0, 0.0), 2.0, 10, 8, 4);
  std::mt19937 rng(4);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  int compared = 0;
  for (int trial = 0; trial < 200; ++trial) {
    // Inside the box, or outside pointing anywhere.
    const Eigen::Vector3d from(-14.0 + 28.0 * u(rng), -9.0 + 24.0 * u(rng), -2.0 + 12.0 * u(rng));
    const Eigen::Vector3d dir(u(rng) - 0.5, u(rng) - 0.5, u(rng) - 0.5);
    std::vector<std::int64_t> traced;
    g.TraceRay(from, dir, traced);
    const std::vector<std::int64_t> walked = Walk(g, from, dir);
    EXPECT_EQ(traced, walked) << "trial " << trial;
    compared += !walked.empty();
  }
  EXPECT_GT(compared, 50);  // enough rays actually cross the box
}

TEST(VoxelGridTest, AxisAlignedAndVerticalRays) {
  const VoxelGrid g(Eigen::Vector3d::Zero(), 1.0, 4, 3, 5);
  std::vector<std::int64_t> cells;
  // Straight up from the middle of cell (1, 1, 0): every layer once.
  EXPECT_EQ(g.TraceRay({1.5, 1.5, 0.5}, {0.0, 0.0, 1.0}, cells), 5u);
  EXPECT_THAT(cells, ::testing::ElementsAre(g.Index(1, 1, 0), g.Index(1, 1, 1), g.Index(1, 1, 2),
                                            g.Index(1, 1, 3), g.Index(1, 1, 4)));
  cells.clear();
  EXPECT_EQ(g.TraceRay({-3.0, 0.5, 0.5}, {1.0, 0.0, 0.0}, cells), 4u);  // enters from outside
  cells.clear();
  EXPECT_EQ(g.TraceRay({-3.0, 0.5, 0.5}, {-1.0, 0.0, 0.0}, cells), 0u);  // points away
}

TEST(VoxelGridTest, FaceNeighbourPairsAreEveryPairSharingAFaceOnce) {
  const VoxelGrid g(Eigen::Vector3d::Zero(), 2.0, 3, 4, 2);
  const auto pairs = FaceNeighbourPairs(g);
  // 3 n - (nx ny + ny nz + nz nx) = 72 - (12 + 8 + 6)
  EXPECT_EQ(pairs.size(), 46u);
  std::set<std::pair<std::int64_t, std::int64_t>> seen;
  for (const auto& [a, b] : pairs) {
    ASSERT_LT(a, b);
    const Eigen::Vector3i d = g.Coordinates(b) - g.Coordinates(a);
    EXPECT_EQ(d.cwiseAbs().sum(), 1) << a << " " << b;
    EXPECT_TRUE(seen.insert({a, b}).second) << a << " " << b;
  }
  // and every face: each cell has as many pairs as it has neighbours
  std::vector<int> degree(static_cast<std::size_t>(g.num_cells()), 0);
  for (const auto& [a, b] : pairs) {
    ++degree[static_cast<std::size_t>(a)];
    ++degree[static_cast<std::size_t>(b)];
  }
  EXPECT_EQ(degree[static_cast<std::size_t>(g.Index(0, 0, 0))], 3);
  EXPECT_EQ(degree[static_cast<std::size_t>(g.Index(1, 1, 0))], 5);
}

TEST(VoxelGridTest, SatelliteDirectionIsEastNorthUp) {
  EXPECT_TRUE(SatelliteDirection(90.0, 0.0).isApprox(Eigen::Vector3d(0, 0, 1), 1e-12));
  EXPECT_TRUE(SatelliteDirection(0.0, 0.0).isApprox(Eigen::Vector3d(0, 1, 0), 1e-12));
  EXPECT_TRUE(SatelliteDirection(0.0, 90.0).isApprox(Eigen::Vector3d(1, 0, 0), 1e-12));
  EXPECT_NEAR(SatelliteDirection(30.0, 200.0).norm(), 1.0, 1e-12);
}

}  // namespace
}  // namespace fleetmap::occupancy

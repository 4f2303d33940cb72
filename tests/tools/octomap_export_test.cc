#include "tools/export/octomap_export.h"

#include <octomap/OcTree.h>

#include <fstream>
#include <iterator>
#include <memory>
#include <sstream>

#include <gtest/gtest.h>

#include "tests/testing/temp_dir.h"

namespace fleetmap::exporting {
namespace {

class OctomapExportTest : public ::testing::Test {
 protected:
  occupancy::VoxelGrid grid_{Eigen::Vector3d(10.0, -4.0, 0.0), 2.0, 4, 3, 2};
  const std::vector<std::int64_t> cells_{grid_.Index(0, 0, 0), grid_.Index(3, 2, 1),
                                         grid_.Index(1, 1, 0)};
  const std::vector<double> p_{0.9, 0.1, 0.6};
  testing::ScopedTempDir dir_;
};

octomap::OcTreeNode* At(octomap::OcTree& tree, const Eigen::Vector3d& p) {
  return tree.search(static_cast<float>(p.x()), static_cast<float>(p.y()),
                     static_cast<float>(p.z()));
}

TEST_F(OctomapExportTest, BinaryTreeHoldsTheOccupiedAndFreeCells) {
  const auto path = dir_ / "map.bt";
  ASSERT_TRUE(WriteOctomap(grid_, cells_, p_, path));
  octomap::OcTree tree(path.string());
  EXPECT_DOUBLE_EQ(tree.getResolution(), 2.0);
  EXPECT_EQ(tree.getNumLeafNodes(), 3u);
  for (std::size_t i = 0; i < cells_.size(); ++i) {
    octomap::OcTreeNode* node = At(tree, grid_.Center(cells_[i]));
    ASSERT_NE(node, nullptr) << i;
    EXPECT_EQ(tree.isNodeOccupied(node), p_[i] >= 0.5) << i;
  }
  EXPECT_EQ(At(tree, grid_.Center(grid_.Index(2, 0, 0))), nullptr);  // not observed
}

// The .bt file is written without OcTree::writeBinary (whose Debian build
// prints " done." on stderr): it must be the bytes OctoMap itself writes
// for the same tree, and nothing may reach stderr.
TEST_F(OctomapExportTest, BinaryTreeIsWhatOctomapWritesAndPrintsNothing) {
  const auto path = dir_ / "map.bt";
  ::testing::internal::CaptureStderr();
  const Status written = WriteOctomap(grid_, cells_, p_, path);
  EXPECT_EQ(::testing::internal::GetCapturedStderr(), "");
  ASSERT_TRUE(written) << written.error();
  std::ifstream in(path, std::ios::binary);
  const std::string ours((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  octomap::OcTree tree(path.string());
  std::ostringstream theirs;
  ::testing::internal::CaptureStderr();  // OctoMap's own writer may print
  ASSERT_TRUE(tree.writeBinary(theirs));
  (void)::testing::internal::GetCapturedStderr();
  EXPECT_EQ(ours, theirs.str());
}

// A sparse map (as agents and the merger publish them): every voxel at its
// lattice centre, (i + 0.5) * resolution, with its probability.
TEST_F(OctomapExportTest, SparseMapsAreWrittenVoxelByVoxel) {
  occupancy::SparseOccupancyMap map;
  map.agent_id = "merger";
  map.frame_id = "enu:48.1,11.5,500.000";
  map.resolution_m = 5.0;
  map.keys = {{-3, 0, 0}, {-3, 1, 2}, {4, -2, 0}};
  map.log_odds = {2.0f, -1.5f, 0.0f};
  const auto path = dir_ / "merged.ot";
  ASSERT_TRUE(WriteOctomap(map, path));
  std::unique_ptr<octomap::AbstractOcTree> read(octomap::AbstractOcTree::read(path.string()));
  auto* tree = dynamic_cast<octomap::OcTree*>(read.get());
  ASSERT_NE(tree, nullptr);
  EXPECT_EQ(tree->getNumLeafNodes(), 3u);
  for (std::size_t i = 0; i < map.keys.size(); ++i) {
    const auto& k = map.keys[i];
    const Eigen::Vector3d centre((k.ix + 0.5) * 5.0, (k.iy + 0.5) * 5.0, (k.iz + 0.5) * 5.0);
    octomap::OcTreeNode* node = At(*tree, centre);
    ASSERT_NE(node, nullptr) << i;
    EXPECT_NEAR(node->getOccupancy(), 1.0 / (1.0 + std::exp(-map.log_odds[i])), 1e-5) << i;
  }
  map.keys.clear();
  map.log_odds.clear();
  const auto empty = WriteOctomap(map, dir_ / "empty.bt");
  ASSERT_FALSE(empty);
  EXPECT_NE(empty.error().find("no voxel"), std::string::npos);
}

TEST_F(OctomapExportTest, FullTreeKeepsTheProbabilities) {
  const auto path = dir_ / "map.ot";
  ASSERT_TRUE(WriteOctomap(grid_, cells_, p_, path));
  std::unique_ptr<octomap::AbstractOcTree> read(octomap::AbstractOcTree::read(path.string()));
  auto* tree = dynamic_cast<octomap::OcTree*>(read.get());
  ASSERT_NE(tree, nullptr);
  for (std::size_t i = 0; i < cells_.size(); ++i) {
    octomap::OcTreeNode* node = At(*tree, grid_.Center(cells_[i]));
    ASSERT_NE(node, nullptr);
    EXPECT_NEAR(node->getOccupancy(), p_[i], 1e-5);
  }
}

TEST_F(OctomapExportTest, BadRequestsNameTheFileAndKeepWhatWasThere) {
  const auto path = dir_ / "map.bt";
  std::ofstream(path) << "old";
  const std::vector<double> one{0.5};
  const auto wrong = WriteOctomap(grid_, cells_, one, path);
  ASSERT_FALSE(wrong);
  EXPECT_NE(wrong.error().find("map.bt"), std::string::npos);
  const auto extension = WriteOctomap(grid_, cells_, p_, dir_ / "map.png");
  ASSERT_FALSE(extension);
  EXPECT_NE(extension.error().find(".bt or .ot"), std::string::npos);
  const auto missing = WriteOctomap(grid_, cells_, p_, dir_ / "no" / "such" / "map.bt");
  EXPECT_FALSE(missing);
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  EXPECT_EQ(s.str(), "old");
}

}  // namespace
}  // namespace fleetmap::exporting

#include "core/io/install_paths.h"

#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "tests/testing/temp_dir.h"

namespace fleetmap {
namespace {

TEST(InstallPathsTest, AnInstalledTreeIsFoundFromTheExecutablesDirectory) {
  testing::ScopedTempDir dir;
  const std::filesystem::path build_config = dir / "src" / "config";
  const std::filesystem::path bin = dir / "prefix" / "bin";
  std::filesystem::create_directories(bin);
  // Not installed (no share/fleetmap/config beside bin/): the build tree's.
  EXPECT_EQ(ConfigDirFor(bin, build_config), build_config);
  EXPECT_EQ(ConfigDirFor({}, build_config), build_config);
  const std::filesystem::path installed = dir / "prefix" / "share" / "fleetmap" / "config";
  std::filesystem::create_directories(installed);
  EXPECT_EQ(ConfigDirFor(bin, build_config), installed);
  // A file of that name is not a configuration directory.
  std::filesystem::remove(installed);
  std::ofstream(installed) << "not a directory";
  EXPECT_EQ(ConfigDirFor(bin, build_config), build_config);
}

TEST(InstallPathsTest, TheTestBinaryRunsFromTheBuildTree) {
  // This test binary is not installed: it finds the source tree's config/,
  // and a companion binary that is not beside it where the build put it.
  EXPECT_EQ(ConfigDir(), std::filesystem::path(FLEETMAP_SOURCE_DIR) / "config");
  EXPECT_TRUE(std::filesystem::is_regular_file(ConfigDir() / "cyclonedds-localhost.xml"));
  EXPECT_EQ(CompanionBinary("no-such-binary", "/build/path"), "/build/path");
  EXPECT_FALSE(ExecutableDir().empty());
}

TEST(InstallPathsTest, AConfigsRelativePathIsRelativeToTheConfigFile) {
  EXPECT_EQ(ResolveAgainstConfigFile("scenarios/room.txtpb", "/etc/fleetmap/agent.txtpb"),
            "/etc/fleetmap/scenarios/room.txtpb");
  EXPECT_EQ(ResolveAgainstConfigFile("../maps/a.txtpb", "/etc/fleetmap/agent.txtpb"),
            "/etc/maps/a.txtpb");
  EXPECT_EQ(ResolveAgainstConfigFile("/abs/room.txtpb", "/etc/fleetmap/agent.txtpb"),
            "/abs/room.txtpb");
  EXPECT_EQ(ResolveAgainstConfigFile("", "/etc/fleetmap/agent.txtpb"), "");
  // A config named relative to the working directory keeps that base.
  EXPECT_EQ(ResolveAgainstConfigFile("room.txtpb", "configs/agent.txtpb"), "configs/room.txtpb");
  EXPECT_EQ(ResolveAgainstConfigFile("room.txtpb", "agent.txtpb"), "room.txtpb");
}

}  // namespace
}  // namespace fleetmap

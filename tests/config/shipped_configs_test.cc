// Every file shipped in config/ is loaded by the loader of its kind and
// validated. A file no loader claims fails the test: a new kind of config
// must come with its loader here.
#include <filesystem>

#include <gtest/gtest.h>

#include "core/io/options_file.h"
#include "core/scenario/scenario.h"

namespace fleetmap {
namespace {

TEST(ShippedConfigsTest, EveryConfigFileLoads) {
  const std::filesystem::path root = FLEETMAP_SOURCE_DIR "/config";
  int loaded = 0;
  for (const auto& entry : std::filesystem::recursive_directory_iterator(root)) {
    if (!entry.is_regular_file()) continue;
    const auto& path = entry.path();
    const std::string relative = std::filesystem::relative(path, root).string();
    SCOPED_TRACE(relative);
    if (relative.starts_with("scenarios/") && path.extension() == ".txtpb") {
      const auto scenario = ReadScenarioFile(path);
      EXPECT_TRUE(scenario) << scenario.error();
    } else if (relative.starts_with("matching") && path.extension() == ".txtpb") {
      const auto options = ReadMatchingOptionsFile(path);
      EXPECT_TRUE(options) << options.error();
    } else {
      ADD_FAILURE() << "no loader for config/" << relative;
      continue;
    }
    ++loaded;
  }
  EXPECT_GE(loaded, 3);
}

}  // namespace
}  // namespace fleetmap

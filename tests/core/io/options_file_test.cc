#include "core/io/options_file.h"

#include <filesystem>
#include <fstream>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace fleetmap {
namespace {

using ::testing::HasSubstr;

TEST(OptionsFileTest, ShippedDefaultsFileEqualsTheBuiltInDefaults) {
  const auto options = ReadMatchingOptionsFile(FLEETMAP_SOURCE_DIR "/config/matching.txtpb");
  ASSERT_TRUE(options) << options.error();
  EXPECT_EQ(ToProto(*options).SerializeAsString(), ToProto(MatchingOptions{}).SerializeAsString());
}

class OptionsFileErrorTest : public ::testing::Test {
 protected:
  std::filesystem::path Write(const std::string& text) {
    const auto path = std::filesystem::temp_directory_path() /
                      ("fleetmap_options_" + std::to_string(::getpid()) + ".txtpb");
    std::ofstream(path) << text;
    paths_.push_back(path);
    return path;
  }
  void TearDown() override {
    for (const auto& p : paths_) std::filesystem::remove(p);
  }
  std::vector<std::filesystem::path> paths_;
};

TEST_F(OptionsFileErrorTest, UnknownKeyIsAnErrorNamingFileAndKey) {
  const auto path = Write("nt: 3\nv_treshold: 0.1\n");
  const auto r = ReadMatchingOptionsFile(path);
  ASSERT_FALSE(r);
  EXPECT_THAT(r.error(), HasSubstr(path.string() + ":2:"));
  EXPECT_THAT(r.error(), HasSubstr("v_treshold"));
}

TEST_F(OptionsFileErrorTest, InvalidValueNamesFileFieldAndValue) {
  const auto path = Write("method: MATCHING_METHOD_ROTATION\nnt: 9\n");
  const auto r = ReadMatchingOptionsFile(path);
  ASSERT_FALSE(r);
  EXPECT_THAT(r.error(), HasSubstr(path.string() + ": MatchingOptions.nt: value 9"));
}

TEST_F(OptionsFileErrorTest, UnsetFieldsKeepDefaultsAndSetOnesApply) {
  const auto r =
      ReadMatchingOptionsFile(Write("method: MATCHING_METHOD_ROTATION\nv_threshold: 0.05\n"));
  ASSERT_TRUE(r) << r.error();
  EXPECT_EQ(r->method, MatchingMethod::kRotation);
  EXPECT_EQ(r->v_threshold, 0.05);
  EXPECT_EQ(r->nt, MatchingOptions{}.nt);
}

TEST_F(OptionsFileErrorTest, SelectionIsReadAndUnknownValuesAreRejected) {
  const auto r = ReadMatchingOptionsFile(Write("selection: CANDIDATE_SELECTION_BEST_VISIBILITY\n"));
  ASSERT_TRUE(r) << r.error();
  EXPECT_EQ(r->selection, MatchingOptions::Selection::kBestVisibility);
  const auto bad = ReadMatchingOptionsFile(Write("selection: 7\n"));
  ASSERT_FALSE(bad);
  EXPECT_THAT(bad.error(), HasSubstr("selection: value 7 is not a CandidateSelection"));
}

TEST_F(OptionsFileErrorTest, MissingFileIsAnError) {
  EXPECT_THAT(ReadMatchingOptionsFile("/nonexistent/matching.txtpb").error(),
              HasSubstr("/nonexistent/matching.txtpb: cannot open"));
}

}  // namespace
}  // namespace fleetmap

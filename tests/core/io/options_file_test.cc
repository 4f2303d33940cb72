#include "core/io/options_file.h"

#include <filesystem>
#include <fstream>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "core/io/text_proto.h"

namespace fleetmap {
namespace {

using ::testing::HasSubstr;

TEST(OptionsFileTest, ShippedDefaultsFileEqualsTheBuiltInDefaults) {
  const auto options = ReadMatchingOptionsFile(FLEETMAP_SOURCE_DIR "/config/matching.txtpb");
  ASSERT_TRUE(options) << options.error();
  EXPECT_EQ(ToProto(*options).SerializeAsString(), ToProto(MatchingOptions{}).SerializeAsString());
  // ... and writes every field out.
  proto::MatchingOptions message;
  ASSERT_TRUE(ReadTextProtoFile(FLEETMAP_SOURCE_DIR "/config/matching.txtpb", message));
  const google::protobuf::Descriptor* descriptor = message.GetDescriptor();
  for (int i = 0; i < descriptor->field_count(); ++i) {
    const google::protobuf::FieldDescriptor* field = descriptor->field(i);
    if (field->has_presence()) {
      EXPECT_TRUE(message.GetReflection()->HasField(message, field)) << field->name();
    }
  }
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

TEST_F(OptionsFileErrorTest, MismatchTestIsReadAndUnknownValuesAreRejected) {
  const auto r = ReadMatchingOptionsFile(
      Write("mismatch_test: MISMATCH_TEST_BAYES_FACTOR\nbayes_factor: 6\n"));
  ASSERT_TRUE(r) << r.error();
  EXPECT_EQ(r->mismatch_test, MatchingOptions::MismatchTest::kBayesFactor);
  EXPECT_EQ(r->bayes_factor, 6.0);
  const auto back = ApplyProto(ToProto(*r), MatchingOptions{});
  EXPECT_EQ(back.mismatch_test, MatchingOptions::MismatchTest::kBayesFactor);
  const auto bad = ReadMatchingOptionsFile(Write("mismatch_test: 5\n"));
  ASSERT_FALSE(bad);
  EXPECT_THAT(bad.error(), HasSubstr("mismatch_test: value 5 is not a MismatchTest"));
  const auto low = ReadMatchingOptionsFile(Write("bayes_factor: 1\n"));
  ASSERT_FALSE(low);
  EXPECT_THAT(low.error(),
              HasSubstr("MatchingOptions.bayes_factor: value 1 must be finite and > 1"));
}

TEST_F(OptionsFileErrorTest, MismatchToleranceIsReadAndChecked) {
  const auto r = ReadMatchingOptionsFile(Write("mismatch_tolerance_rings: 2\n"));
  ASSERT_TRUE(r) << r.error();
  EXPECT_EQ(r->mismatch_tolerance_rings, 2);
  EXPECT_EQ(ApplyProto(ToProto(*r), MatchingOptions{}).mismatch_tolerance_rings, 2);
  const auto bad = ReadMatchingOptionsFile(Write("mismatch_tolerance_rings: 5\n"));
  ASSERT_FALSE(bad);
  EXPECT_THAT(bad.error(),
              HasSubstr("MatchingOptions.mismatch_tolerance_rings: value 5 is outside [0, 3]"));
}

// The switches that are off by default: each read, written back, and a
// value that is not a bool refused with the field's name.
struct BoolField {
  const char* name;
  bool MatchingOptions::*field;
};

class OptionsFileBoolTest : public OptionsFileErrorTest,
                            public ::testing::WithParamInterface<BoolField> {};

TEST_P(OptionsFileBoolTest, IsReadWrittenAndChecked) {
  const BoolField f = GetParam();
  const auto r = ReadMatchingOptionsFile(Write(std::string(f.name) + ": true\n"));
  ASSERT_TRUE(r) << r.error();
  EXPECT_TRUE((*r).*f.field);
  EXPECT_TRUE(ApplyProto(ToProto(*r), MatchingOptions{}).*f.field);
  EXPECT_FALSE(MatchingOptions{}.*f.field);
  const auto bad = ReadMatchingOptionsFile(Write(std::string(f.name) + ": maybe\n"));
  ASSERT_FALSE(bad);
  EXPECT_THAT(bad.error(), HasSubstr(f.name));
}

INSTANTIATE_TEST_SUITE_P(
    Switches, OptionsFileBoolTest,
    ::testing::Values(
        BoolField{"area_weighted_move", &MatchingOptions::area_weighted_move},
        BoolField{"informative_by_base_rate", &MatchingOptions::informative_by_base_rate},
        BoolField{"separation_among_passing", &MatchingOptions::separation_among_passing},
        BoolField{"ray_seen_only", &MatchingOptions::ray_seen_only},
        BoolField{"ray_once_per_visit", &MatchingOptions::ray_once_per_visit},
        BoolField{"ray_not_seen_only", &MatchingOptions::ray_not_seen_only}),
    [](const auto& param_info) { return std::string(param_info.param.name); });

TEST_F(OptionsFileErrorTest, RayHalvesCannotBothBeKeptAlone) {
  const auto r = ReadMatchingOptionsFile(Write("ray_seen_only: true\nray_not_seen_only: true\n"));
  ASSERT_FALSE(r);
  EXPECT_THAT(r.error(), HasSubstr("MatchingOptions.ray_not_seen_only"));
  EXPECT_THAT(r.error(), HasSubstr("ray_seen_only"));
}

TEST_F(OptionsFileErrorTest, UnclearAssociationFieldsAreReadAndChecked) {
  const auto r =
      ReadMatchingOptionsFile(Write("association_margin: 1.5\nduplicate_distance_m: 3\n"));
  ASSERT_TRUE(r) << r.error();
  EXPECT_EQ(r->association_margin, 1.5);
  EXPECT_EQ(r->duplicate_distance_m, 3.0);
  const MatchingOptions back = ApplyProto(ToProto(*r), MatchingOptions{});
  EXPECT_EQ(back.association_margin, 1.5);
  EXPECT_EQ(back.duplicate_distance_m, 3.0);
  const auto bad = ReadMatchingOptionsFile(Write("association_margin: 0.5\n"));
  ASSERT_FALSE(bad);
  EXPECT_THAT(bad.error(), HasSubstr("MatchingOptions.association_margin: value 0.5 must be 0 "
                                     "(off) or >= 1"));
}

TEST_F(OptionsFileErrorTest, RayReachIsReadWrittenAndChecked) {
  const auto r = ReadMatchingOptionsFile(Write("ray_reach_m: 2.5\n"));
  ASSERT_TRUE(r) << r.error();
  EXPECT_EQ(r->ray_reach_m, 2.5);
  EXPECT_EQ(ApplyProto(ToProto(*r), MatchingOptions{}).ray_reach_m, 2.5);
  EXPECT_EQ(MatchingOptions{}.ray_reach_m, 0.0);  // off: the thesis' check stage
  const auto bad = ReadMatchingOptionsFile(Write("ray_reach_m: -1\n"));
  ASSERT_FALSE(bad);
  EXPECT_THAT(bad.error(), HasSubstr("MatchingOptions.ray_reach_m: value -1 is outside [0, 100]"));
}

TEST_F(OptionsFileErrorTest, TheObservedOverlapIsRead) {
  const auto r = ReadMatchingOptionsFile(Write("min_observed_common_cells: 3\n"));
  ASSERT_TRUE(r) << r.error();
  EXPECT_EQ(r->min_observed_common_cells, 3);
  EXPECT_EQ(ApplyProto(ToProto(*r), MatchingOptions{}).min_observed_common_cells, 3);
  EXPECT_EQ(MatchingOptions{}.min_observed_common_cells, 0);  // off
  const auto bad = ReadMatchingOptionsFile(Write("min_observed_common_cells: -1\n"));
  ASSERT_FALSE(bad);
  EXPECT_THAT(bad.error(),
              HasSubstr("MatchingOptions.min_observed_common_cells: value -1 must be >= 0"));
}

TEST_F(OptionsFileErrorTest, SeparatedSelectionAndItsFieldsAreRead) {
  const auto r = ReadMatchingOptionsFile(
      Write("selection: CANDIDATE_SELECTION_SEPARATED\nseparation_marked_weight: 2\n"
            "separation_min_score: 4\nseparation_margin: 6\nseparation_distance_m: 1.5\n"
            "separation_association_slack: 99\n"));
  ASSERT_TRUE(r) << r.error();
  EXPECT_EQ(r->selection, MatchingOptions::Selection::kSeparated);
  EXPECT_EQ(r->separation_marked_weight, 2.0);
  EXPECT_EQ(r->separation_min_score, 4.0);
  EXPECT_EQ(r->separation_margin, 6.0);
  EXPECT_EQ(r->separation_distance_m, 1.5);
  const MatchingOptions back = ApplyProto(ToProto(*r), MatchingOptions{});
  EXPECT_EQ(back.selection, MatchingOptions::Selection::kSeparated);
  EXPECT_EQ(back.separation_margin, 6.0);
  EXPECT_EQ(r->separation_association_slack, 99);
  EXPECT_EQ(back.separation_association_slack, 99);
  EXPECT_EQ(MatchingOptions{}.separation_association_slack, 0);  // as many: the rule before
  const auto bad_slack = ReadMatchingOptionsFile(Write("separation_association_slack: -2\n"));
  ASSERT_FALSE(bad_slack);
  EXPECT_THAT(bad_slack.error(), HasSubstr("MatchingOptions.separation_association_slack: value -2 "
                                           "is outside [0, 1000]"));
  const auto bad = ReadMatchingOptionsFile(Write("separation_distance_m: -1\n"));
  ASSERT_FALSE(bad);
  EXPECT_THAT(bad.error(),
              HasSubstr("MatchingOptions.separation_distance_m: value -1 must be finite and > 0"));
}

TEST_F(OptionsFileErrorTest, MissingFileIsAnError) {
  EXPECT_THAT(ReadMatchingOptionsFile("/nonexistent/matching.txtpb").error(),
              HasSubstr("/nonexistent/matching.txtpb: cannot open"));
}

}  // namespace
}  // namespace fleetmap

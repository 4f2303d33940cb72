// The shipped example of thesis Fig. 3.6 (examples/fig3_6): transmitters at
// equal distances make the classical methods pick a wrong rotation; the
// visibility check stage finds the right match.
#include <algorithm>
#include <numbers>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "core/io/map_file.h"
#include "core/matching/map_combiner.h"
#include "core/matching/map_matcher.h"
#include "tests/testing/test_maps.h"

namespace fleetmap {
namespace {

using testing::IsNearlyRigid;
using ::testing::UnorderedElementsAre;

class Fig36ExampleTest : public ::testing::TestWithParam<MatchingMethod> {
 protected:
  void SetUp() override {
    auto user = ReadMapFile(FLEETMAP_SOURCE_DIR "/examples/fig3_6/user.txtpb");
    auto prior = ReadMapFile(FLEETMAP_SOURCE_DIR "/examples/fig3_6/prior.txtpb");
    ASSERT_TRUE(user) << user.error();
    ASSERT_TRUE(prior) << prior.error();
    user_ = *user;
    prior_ = *prior;
    options_.method = GetParam();
  }
  // Truth of examples/fig3_6/make_maps.py: prior_from_world rotates by 37
  // degrees and translates by (12, -5) m; the user map is in the world frame.
  static Rigid2d TrueUserFromPrior() {
    return Rigid2d(37.0 * std::numbers::pi / 180.0, Eigen::Vector2d(12.0, -5.0)).inverse();
  }

  HybridMap user_, prior_;
  MatchingOptions options_;
};

TEST_P(Fig36ExampleTest, ClassicalMethodAloneMergesWrongly) {
  options_.check_stage = false;
  const Result<MatchResult> r = MatchMaps(user_, prior_, options_);
  ASSERT_TRUE(r);
  ASSERT_EQ(r->verdict, MatchVerdict::kMerged);
  EXPECT_THAT(r->associations, ::testing::Not(UnorderedElementsAre(
                                   Association{0, 12}, Association{1, 10}, Association{2, 11})));
  EXPECT_GT(*r->mismatch.v_ratio(), 0.5);  // its own visibility contradicts it
}

TEST_P(Fig36ExampleTest, CheckStageFindsTheTrueMatch) {
  const Result<MatchResult> r = MatchMaps(user_, prior_, options_);
  ASSERT_TRUE(r);
  ASSERT_EQ(r->verdict, MatchVerdict::kMerged) << r->reason;
  EXPECT_THAT(r->associations,
              UnorderedElementsAre(Association{0, 12}, Association{1, 10}, Association{2, 11}));
  EXPECT_THAT(r->user_from_prior, IsNearlyRigid(TrueUserFromPrior(), 0.01, 0.1));
  EXPECT_GT(r->tried.size(), 1u);  // the first candidate was the wrong one
  EXPECT_EQ(r->tried.front().outcome, CheckOutcome::kRejectedMismatch);

  // The combined map gains transmitter D at its true place (0, -8).
  const HybridMap combined =
      CombineMaps(user_, prior_, r->user_from_prior, r->associations, options_.particle_grid_m);
  ASSERT_EQ(combined.transmitters.size(), 4u);
  EXPECT_NEAR((combined.FindTransmitter(3)->position - Eigen::Vector2d(0.0, -8.0)).norm(), 0.0,
              0.15);
}

INSTANTIATE_TEST_SUITE_P(BothMethods, Fig36ExampleTest,
                         ::testing::Values(MatchingMethod::kStandard, MatchingMethod::kRotation),
                         [](const auto& param_info) {
                           return std::string(MatchingMethodName(param_info.param));
                         });

}  // namespace
}  // namespace fleetmap

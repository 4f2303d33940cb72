#include "core/evaluation/match_evaluation.h"

#include <algorithm>
#include <numbers>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "core/scenario/scenario_geometry.h"
#include "tests/testing/test_maps.h"

namespace fleetmap {
namespace {

using ::testing::Contains;
using ::testing::HasSubstr;

// World: the true map of the symmetric room (ids = scene ids). The user map
// lacks vTx6, the prior map lacks vTx5; each is in its own frame.
class MatchEvaluationTest : public ::testing::Test {
 protected:
  void SetUp() override {
    scenario_ = testing::ShippedScenario("symmetric_room");
    const ScenarioGeometry geometry(scenario_);
    const HybridMap world = geometry.TrueMap(1.0);
    for (const Transmitter& t : world.transmitters) truth_.world_position[t.id] = t.position;
    world_from_user_ = Rigid2d(0.4, Eigen::Vector2d(3, -2));
    world_from_prior_ = Rigid2d(-1.1, Eigen::Vector2d(-20, 7));
    HybridMap user_world = world, prior_world = world;
    std::erase_if(user_world.transmitters, [](const Transmitter& t) { return t.id == 6; });
    std::erase_if(prior_world.transmitters, [](const Transmitter& t) { return t.id == 5; });
    user_ = TransformHybridMap(user_world, world_from_user_.inverse());
    prior_ = TransformHybridMap(prior_world, world_from_prior_.inverse());
    for (TransmitterId id : {0u, 1u, 2u, 3u, 4u}) right_.push_back({id, id});
  }
  Rigid2d TrueUserFromPrior() const { return world_from_user_.inverse() * world_from_prior_; }
  MatchEvaluation Evaluate(const Rigid2d& user_from_prior,
                           const std::vector<Association>& associations) const {
    return EvaluateMerge(user_, world_from_user_, prior_, world_from_prior_, user_from_prior,
                         associations, truth_, 0.1);
  }

  Scenario scenario_;
  EvaluationTruth truth_;
  Rigid2d world_from_user_, world_from_prior_;
  HybridMap user_, prior_;
  std::vector<Association> right_;
};

TEST_F(MatchEvaluationTest, RightMatchSucceeds) {
  const MatchEvaluation e = Evaluate(TrueUserFromPrior(), right_);
  EXPECT_EQ(e.outcome, MatchOutcome::kSuccess);
  EXPECT_TRUE(e.merged);
  EXPECT_FALSE(e.wrong_merge);
  EXPECT_TRUE(e.reasons.empty());
}

// A map's transmitters measured against the truth in the world frame: the
// ones the truth knows, in the map's order, each with its distance and std.
TEST_F(MatchEvaluationTest, TransmitterErrorsMeasureInTheWorldFrame) {
  HybridMap map = user_;
  const auto moved = std::find_if(map.transmitters.begin(), map.transmitters.end(),
                                  [](const Transmitter& t) { return t.id == 2; });
  ASSERT_NE(moved, map.transmitters.end());
  // 3 m along the world's x axis, expressed in the map's frame.
  moved->position += world_from_user_.inverse().rotation() * Eigen::Vector2d(3.0, 0.0);
  moved->covariance = Eigen::Vector2d(0.25, 0.04).asDiagonal();
  Transmitter unknown = *moved;
  unknown.id = 99;
  map.transmitters.push_back(unknown);
  const std::vector<TransmitterError> errors = TransmitterErrors(map, world_from_user_, truth_);
  ASSERT_EQ(errors.size(), map.transmitters.size() - 1);  // not 99
  for (std::size_t i = 0; i < errors.size(); ++i) {
    EXPECT_EQ(errors[i].id, map.transmitters[i].id);
    if (errors[i].id == 2) {
      EXPECT_NEAR(errors[i].error_m, 3.0, 1e-9);
      EXPECT_NEAR(errors[i].std_m, 0.5, 1e-9);
    } else {
      EXPECT_NEAR(errors[i].error_m, 0.0, 1e-9) << errors[i].id;
      EXPECT_EQ(errors[i].std_m, 0.0);
    }
  }
  // In a wrong frame every transmitter is off.
  for (const TransmitterError& e : TransmitterErrors(map, world_from_prior_, truth_)) {
    EXPECT_GT(e.error_m, 2.0) << e.id;
  }
}

TEST_F(MatchEvaluationTest, WrongAssociationFails) {
  std::vector<Association> swapped = right_;
  swapped[1] = {1, 2};
  swapped[2] = {2, 1};
  const MatchEvaluation e = Evaluate(TrueUserFromPrior(), swapped);
  EXPECT_EQ(e.outcome, MatchOutcome::kFailure);
  EXPECT_TRUE(e.wrong_merge);
  EXPECT_THAT(e.reasons, Contains(HasSubstr("wrong association: user 1 <- prior 2")));
}

TEST_F(MatchEvaluationTest, MissedAssociationDuplicatesAndFails) {
  const std::vector<Association> missing(right_.begin(), right_.end() - 1);  // 4 not associated
  const MatchEvaluation e = Evaluate(TrueUserFromPrior(), missing);
  EXPECT_EQ(e.outcome, MatchOutcome::kFailure);
  EXPECT_THAT(e.reasons, Contains(HasSubstr("transmitter 4 not associated: duplicated")));
}

TEST_F(MatchEvaluationTest, MissedAssociationOfAWrongInputEstimateIsExempt) {
  // The prior's estimate of transmitter 4 is 3 m off: not associating it is
  // not a matching error, and its combined copy being off is not either.
  for (Transmitter& t : prior_.transmitters) {
    if (t.id == 4) t.position += Eigen::Vector2d(3.0, 0.0);
  }
  const std::vector<Association> missing(right_.begin(), right_.end() - 1);
  const MatchEvaluation e = Evaluate(TrueUserFromPrior(), missing);
  EXPECT_EQ(e.outcome, MatchOutcome::kSuccess);
  EXPECT_THAT(e.reasons, Contains(HasSubstr("transmitter 4 duplicated, exempt")));
}

TEST_F(MatchEvaluationTest, CombinedTransmitterFarFromTheTruthFails) {
  // Right associations, transform 3 m off: vTx6, known only to the prior, is
  // added 3 m from its true place.
  const Rigid2d off = Rigid2d(0.0, Eigen::Vector2d(3.0, 0.0)) * TrueUserFromPrior();
  const MatchEvaluation e = Evaluate(off, right_);
  EXPECT_EQ(e.outcome, MatchOutcome::kFailure);
  EXPECT_THAT(e.reasons, Contains(HasSubstr("combined transmitter 6 is 3.00 m from the truth")));
}

TEST_F(MatchEvaluationTest, CheckStageRejectionTakesTheOppositeVerdict) {
  MatchResult rejected;
  rejected.verdict = MatchVerdict::kRejected;
  const MatchEvaluation plain_right = Evaluate(TrueUserFromPrior(), right_);
  const MatchEvaluation lost = EvaluateMatch(user_, world_from_user_, prior_, world_from_prior_,
                                             rejected, &plain_right, truth_, 0.1);
  EXPECT_EQ(lost.outcome, MatchOutcome::kFailure);
  EXPECT_FALSE(lost.merged);
  EXPECT_FALSE(lost.wrong_merge);
  std::vector<Association> swapped = right_;
  std::swap(swapped[1].prior_id, swapped[2].prior_id);
  const MatchEvaluation plain_wrong = Evaluate(TrueUserFromPrior(), swapped);
  const MatchEvaluation avoided = EvaluateMatch(user_, world_from_user_, prior_, world_from_prior_,
                                                rejected, &plain_wrong, truth_, 0.1);
  EXPECT_EQ(avoided.outcome, MatchOutcome::kSuccess);
}

TEST_F(MatchEvaluationTest, NoCandidateIsExcludedAndMergedResultsAreEvaluated) {
  MatchResult none;
  none.verdict = MatchVerdict::kNotEnoughReliableTransmitters;
  EXPECT_EQ(
      EvaluateMatch(user_, world_from_user_, prior_, world_from_prior_, none, nullptr, truth_, 0.1)
          .outcome,
      MatchOutcome::kExcluded);
  // A real match of the two maps, both methods with the check stage.
  for (const MatchingMethod method : {MatchingMethod::kStandard, MatchingMethod::kRotation}) {
    MatchingOptions options;
    options.method = method;
    const auto result = MatchMaps(user_, prior_, options);
    ASSERT_TRUE(result);
    const MatchEvaluation e = EvaluateMatch(user_, world_from_user_, prior_, world_from_prior_,
                                            *result, nullptr, truth_, 0.1);
    EXPECT_EQ(e.outcome, MatchOutcome::kSuccess) << ::testing::PrintToString(e.reasons);
  }
}

}  // namespace
}  // namespace fleetmap

// Property tests of the two classical methods (thesis 3.3.1): a map moved by
// a random rigid transform is matched back, with and without the check stage.
#include <algorithm>
#include <numbers>
#include <random>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "core/matching/map_matcher.h"
#include "core/matching/point_association.h"
#include "core/matching/rotation_matcher.h"
#include "core/matching/standard_matcher.h"
#include "tests/testing/test_maps.h"

namespace fleetmap {
namespace {

using testing::IsNearlyRigid;

constexpr double kHalfDegree = 0.5 * std::numbers::pi / 180.0;

struct MethodCase {
  MatchingMethod method;
  int nt;
  bool check_stage;
};
void PrintTo(const MethodCase& c, std::ostream* os) {
  *os << MatchingMethodName(c.method) << " nt=" << c.nt << " check=" << c.check_stage;
}

class RecoversRandomTransformTest : public ::testing::TestWithParam<MethodCase> {};

TEST_P(RecoversRandomTransformTest, NoiselessMapsAreMatchedBack) {
  std::mt19937 rng(1000 + GetParam().nt * 10 + GetParam().check_stage);
  MatchingOptions options;
  options.method = GetParam().method;
  if (GetParam().method == MatchingMethod::kStandard) options.nt = GetParam().nt;
  options.check_stage = GetParam().check_stage;
  for (int trial = 0; trial < 15; ++trial) {
    const HybridMap user = testing::RandomWorldMap(rng, 6, 20.0, 3.0, 15.0, 1.0);
    const Rigid2d prior_from_user = testing::RandomRigid(rng, 500.0);
    const HybridMap prior = TransformHybridMap(user, prior_from_user);
    const Result<MatchResult> result = MatchMaps(user, prior, options);
    ASSERT_TRUE(result) << result.error();
    ASSERT_EQ(result->verdict, MatchVerdict::kMerged) << result->reason;
    EXPECT_THAT(result->user_from_prior,
                IsNearlyRigid(prior_from_user.inverse(), kHalfDegree, 0.1));
    EXPECT_EQ(result->associations.size(), 6u);
    for (const Association& a : result->associations) EXPECT_EQ(a.user_id, a.prior_id);
    if (GetParam().check_stage) {
      EXPECT_LE(*result->mismatch.v_ratio(), options.v_threshold);
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Methods, RecoversRandomTransformTest,
                         ::testing::Values(MethodCase{MatchingMethod::kStandard, 2, false},
                                           MethodCase{MatchingMethod::kStandard, 3, false},
                                           MethodCase{MatchingMethod::kStandard, 4, true},
                                           MethodCase{MatchingMethod::kStandard, 3, true},
                                           MethodCase{MatchingMethod::kRotation, 0, false},
                                           MethodCase{MatchingMethod::kRotation, 0, true}),
                         [](const auto& param_info) {
                           return std::string(MatchingMethodName(param_info.param.method)) +
                                  (param_info.param.method == MatchingMethod::kStandard
                                       ? std::to_string(param_info.param.nt)
                                       : "") +
                                  (param_info.param.check_stage ? "_check" : "_plain");
                         });

// Only part of the transmitters in common: the extension step (3.3.1.1 step
// 4) associates all shared ones and the combination adds the rest.
TEST(ClassicalMethodsTest, PartialOverlapIsExtendedToAllSharedTransmitters) {
  std::mt19937 rng(77);
  const HybridMap world = testing::RandomWorldMap(rng, 8, 20.0, 3.0, 15.0, 1.0);
  HybridMap user = world;
  user.transmitters.erase(user.transmitters.begin());  // user lacks the first
  HybridMap prior_world = world;
  prior_world.transmitters.pop_back();  // prior lacks the last
  const Rigid2d prior_from_world = testing::RandomRigid(rng, 100.0);
  const HybridMap prior = TransformHybridMap(prior_world, prior_from_world);
  for (const MatchingMethod method : {MatchingMethod::kStandard, MatchingMethod::kRotation}) {
    MatchingOptions options;
    options.method = method;
    options.check_stage = false;
    const Result<MatchResult> result = MatchMaps(user, prior, options);
    ASSERT_TRUE(result);
    ASSERT_EQ(result->verdict, MatchVerdict::kMerged);
    EXPECT_EQ(result->associations.size(), 6u);
    EXPECT_THAT(result->user_from_prior, IsNearlyRigid(prior_from_world.inverse(), 1e-6, 1e-6));
  }
}

// The branch-and-bound search returns exactly the k best associations of the
// exhaustive enumeration.
TEST(StandardMethodTest, BranchAndBoundEqualsExhaustiveEnumeration) {
  std::mt19937 rng(5);
  for (int trial = 0; trial < 10; ++trial) {
    const auto user = MatchPointsOf(testing::RandomWorldMap(rng, 6, 15.0, 2.0, 5.0, 1.0), 1.0);
    const auto prior = MatchPointsOf(testing::RandomWorldMap(rng, 5, 15.0, 2.0, 5.0, 1.0), 1.0);
    const int nt = 3;
    std::vector<StandardAssociation> all;
    const auto d = [](const MatchPoint& a, const MatchPoint& b) {
      return (a.position - b.position).norm();
    };
    for (int a = 0; a < 6; ++a)
      for (int b = a + 1; b < 6; ++b)
        for (int c = b + 1; c < 6; ++c)
          for (int x = 0; x < 5; ++x)
            for (int y = 0; y < 5; ++y)
              for (int z = 0; z < 5; ++z) {
                if (x == y || y == z || x == z) continue;
                // Same summation order as the search: pairs (0,1), (0,2), (1,2).
                const double e1 = d(user[a], user[b]) - d(prior[x], prior[y]);
                const double e2 = d(user[a], user[c]) - d(prior[x], prior[z]);
                const double e3 = d(user[b], user[c]) - d(prior[y], prior[z]);
                all.push_back({e1 * e1 + (e2 * e2 + e3 * e3), {a, b, c}, {x, y, z}});
              }
    std::sort(all.begin(), all.end());
    for (const int k : {1, 7, 50}) {
      const auto best = SearchStandardAssociations(user, prior, nt, k, 0.0);
      ASSERT_EQ(best.size(), static_cast<std::size_t>(k));
      for (int i = 0; i < k; ++i) {
        EXPECT_NEAR(best[i].cost, all[i].cost, 1e-9) << "trial " << trial << " k " << k;
      }
    }
  }
}

TEST(StandardMethodTest, CandidatesAreOrderedAndDistinct) {
  std::mt19937 rng(6);
  const HybridMap user = testing::RandomWorldMap(rng, 6, 20.0, 3.0, 5.0, 1.0);
  const HybridMap prior = TransformHybridMap(user, testing::RandomRigid(rng, 50.0));
  MatchingOptions options;
  options.max_list_size = 50;
  options.association_distance_m = 5.0;
  const auto candidates = StandardMethodCandidates(user, prior, options);
  ASSERT_GT(candidates.size(), 1u);
  for (std::size_t i = 1; i < candidates.size(); ++i) {
    EXPECT_LE(candidates[i - 1].criterion, candidates[i].criterion);
    for (std::size_t j = 0; j < i; ++j) {
      EXPECT_NE(candidates[i].associations, candidates[j].associations);
    }
  }
  EXPECT_NEAR(candidates.front().criterion, 0.0, 1e-12);
}

TEST(StandardMethodTest, NeedsNtReliableTransmittersInEachMap) {
  std::mt19937 rng(7);
  HybridMap user = testing::RandomWorldMap(rng, 4, 20.0, 3.0, 5.0, 1.0);
  const HybridMap prior = TransformHybridMap(user, testing::RandomRigid(rng, 50.0));
  user.transmitters[0].covariance = Eigen::Matrix2d::Identity() * 4.0;  // std 2 m: unreliable
  MatchingOptions options;
  options.nt = 4;
  const Result<MatchResult> result = MatchMaps(user, prior, options);
  ASSERT_TRUE(result);
  EXPECT_EQ(result->verdict, MatchVerdict::kNotEnoughReliableTransmitters);
  EXPECT_EQ(result->num_reliable_user, 3);
  EXPECT_EQ(result->num_reliable_prior, 4);
  options.nt = 3;
  EXPECT_EQ(MatchMaps(user, prior, options)->verdict, MatchVerdict::kMerged);
}

TEST(StandardMethodTest, MirroredAssociationsOfASymmetricTriangleAreDropped) {
  // An equilateral triangle: all six permutations have distance cost 0, but
  // the three mirrored ones cannot be realized by a rotation.
  HybridMap user;
  for (int k = 0; k < 3; ++k) {
    Transmitter t;
    t.id = static_cast<TransmitterId>(k);
    const double a = 2 * std::numbers::pi * k / 3;
    t.position = 5.0 * Eigen::Vector2d(std::cos(a), std::sin(a));
    user.transmitters.push_back(t);
  }
  const HybridMap prior = TransformHybridMap(user, Rigid2d(0.3, Eigen::Vector2d(1, 2)));
  const auto candidates = StandardMethodCandidates(user, prior, MatchingOptions{});
  EXPECT_EQ(candidates.size(), 3u);  // the three rotations only
  for (const MatchCandidate& c : candidates) EXPECT_LT(c.residual_rms_m, 1e-9);
}

TEST(RotationMethodTest, OrdersByAssociationCount) {
  std::mt19937 rng(8);
  const HybridMap user = testing::RandomWorldMap(rng, 6, 20.0, 3.0, 5.0, 1.0);
  const HybridMap prior = TransformHybridMap(user, testing::RandomRigid(rng, 50.0));
  MatchingOptions options;
  options.method = MatchingMethod::kRotation;
  options.max_list_size = 100;
  const auto candidates = RotationMethodCandidates(user, prior, options);
  ASSERT_GT(candidates.size(), 1u);
  EXPECT_EQ(candidates.front().criterion, 6.0);
  for (std::size_t i = 1; i < candidates.size(); ++i) {
    EXPECT_GE(candidates[i - 1].criterion, candidates[i].criterion);
    EXPECT_GE(candidates[i].associations.size(), 2u);
  }
}

TEST(RotationMethodTest, NeedsTwoReliableTransmitters) {
  HybridMap user;
  user.transmitters.push_back(Transmitter{});
  const auto candidates = RotationMethodCandidates(user, user, MatchingOptions{});
  EXPECT_TRUE(candidates.empty());
}

TEST(MapMatcherTest, RejectsDifferentHexSizesAndInvalidOptions) {
  HybridMap a, b;
  b.visibility = VisibilityMap(2.0);
  const auto result = MatchMaps(a, b, MatchingOptions{});
  ASSERT_FALSE(result);
  EXPECT_THAT(result.error(), ::testing::HasSubstr("hex side lengths differ"));
  MatchingOptions bad;
  bad.nt = 9;
  EXPECT_THAT(MatchMaps(a, a, bad).error(), ::testing::HasSubstr("MatchingOptions.nt"));
}

// VerifyMatch re-checks an earlier match on newer revisions of the maps.
class VerifyMatchTest : public ::testing::Test {
 protected:
  VerifyMatchTest() {
    std::mt19937 rng(17);
    world_ = testing::RandomWorldMap(rng, 8, 20.0, 4.0, 15.0, 1.0);
    user_from_world_ = testing::RandomRigid(rng, 30.0);
    prior_from_world_ = testing::RandomRigid(rng, 30.0);
  }
  HybridMap User(double fraction) const {
    return testing::AgentView(world_, user_from_world_, "u", 1, fraction);
  }
  HybridMap Prior(double fraction) const {
    return testing::AgentView(world_, prior_from_world_, "p", 1, fraction);
  }
  Rigid2d Truth() const { return user_from_world_ * prior_from_world_.inverse(); }

  HybridMap world_;
  Rigid2d user_from_world_, prior_from_world_;
};

TEST_F(VerifyMatchTest, TheEarlierAssociationsPassOnLargerMaps) {
  MatchingOptions options;
  options.accept_first_without_overlap = false;
  const Result<MatchResult> first = MatchMaps(User(0.5), Prior(0.5), options);
  ASSERT_TRUE(first && first->verdict == MatchVerdict::kMerged) << first->reason;
  const Result<MatchResult> again =
      VerifyMatch(User(1.0), Prior(1.0), first->associations, options);
  ASSERT_TRUE(again);
  ASSERT_EQ(again->verdict, MatchVerdict::kMerged) << again->reason;
  EXPECT_EQ(again->tried.size(), 1u);
  EXPECT_THAT(again->reason, ::testing::HasSubstr("re-verified"));
  EXPECT_THAT(again->user_from_prior, IsNearlyRigid(Truth(), 1e-6, 1e-6));
  EXPECT_LE(*again->mismatch.v_ratio(), options.v_threshold);
  // The same associations and transform a full match of the larger maps gives.
  const Result<MatchResult> full = MatchMaps(User(1.0), Prior(1.0), options);
  ASSERT_TRUE(full && full->verdict == MatchVerdict::kMerged);
  EXPECT_EQ(again->associations, full->associations);
  EXPECT_THAT(again->user_from_prior, IsNearlyRigid(full->user_from_prior, 1e-9, 1e-9));
}

TEST_F(VerifyMatchTest, WrongAssociationsAreRejectedByTheCheckStage) {
  MatchingOptions options;
  options.accept_first_without_overlap = false;
  const HybridMap user = User(1.0), prior = Prior(1.0);
  const Result<MatchResult> right = MatchMaps(user, prior, options);
  ASSERT_TRUE(right && right->verdict == MatchVerdict::kMerged);
  options.association_distance_m = 100.0;  // let the wrong fit through to the check stage
  // Every user transmitter paired with the next one's prior partner.
  std::vector<Association> wrong = right->associations;
  for (std::size_t i = 0; i < wrong.size(); ++i) {
    wrong[i].prior_id = right->associations[(i + 1) % wrong.size()].prior_id;
  }
  const Result<MatchResult> r = VerifyMatch(user, prior, wrong, options);
  ASSERT_TRUE(r);
  EXPECT_EQ(r->verdict, MatchVerdict::kRejected) << r->reason;
  ASSERT_EQ(r->tried.size(), 1u);
  EXPECT_EQ(r->tried[0].outcome, CheckOutcome::kRejectedMismatch);
}

TEST_F(VerifyMatchTest, TooFewRemainingAssociationsCannotBeVerified) {
  MatchingOptions options;
  const Result<MatchResult> first = MatchMaps(User(1.0), Prior(1.0), options);
  ASSERT_TRUE(first && first->verdict == MatchVerdict::kMerged);
  // Transmitters unknown to the maps are skipped; two pairs are below nt = 3.
  std::vector<Association> few(first->associations.begin(), first->associations.begin() + 2);
  few.push_back({999999, 999998});
  const Result<MatchResult> r = VerifyMatch(User(1.0), Prior(1.0), few, options);
  ASSERT_TRUE(r);
  EXPECT_EQ(r->verdict, MatchVerdict::kNotEnoughReliableTransmitters);
  EXPECT_THAT(r->reason, ::testing::HasSubstr("2 of the 3 earlier associations"));
  EXPECT_THAT(VerifyMatch(User(1.0), Prior(1.0), {}, options)->reason,
              ::testing::HasSubstr("the method needs 3"));
}

}  // namespace
}  // namespace fleetmap

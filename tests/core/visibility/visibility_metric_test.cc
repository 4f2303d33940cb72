#include "core/visibility/visibility_metric.h"

#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "tests/testing/test_maps.h"

namespace fleetmap {
namespace {

TEST(HexRatioTest, FollowsEquations312And313) {
  // One visit: alpha = 1.
  EXPECT_DOUBLE_EQ(HexRatio(1.0, 0.0), 0.75);
  EXPECT_DOUBLE_EQ(HexRatio(0.0, 1.0), 0.25);
  // Many visits: alpha becomes negligible.
  EXPECT_NEAR(HexRatio(1000.0, 0.0), 1.0, 1e-6);
  EXPECT_NEAR(HexRatio(300.0, 100.0), 0.75, 1e-5);
  // Two seen, one not seen: (2 + 1/6) / (3 + 1/3).
  EXPECT_DOUBLE_EQ(HexRatio(2.0, 1.0), (2.0 + 1.0 / 6.0) / (3.0 + 1.0 / 3.0));
}

TEST(HexRatioTest, NoEvidenceIsTheLimitOneHalf) {
  EXPECT_EQ(HexRatio(0.0, 0.0), 0.5);
  // Continuity: the ratio tends to 1/2 as W_Y + W_N -> 0, whatever the split.
  EXPECT_NEAR(HexRatio(1e-9, 0.0), 0.5, 1e-8);
  EXPECT_NEAR(HexRatio(0.0, 1e-9), 0.5, 1e-8);
}

class VisibilityMismatchTest : public ::testing::Test {
 protected:
  VisibilityMap user_{1.0};
  VisibilityMap prior_{1.0};
  const std::vector<Association> pairs_{{1, 11}, {2, 12}};
};

TEST_F(VisibilityMismatchTest, CountsCommonAndMarkedHexagons) {
  // (0,0): both pairs agree. (1,0): pair 2 disagrees (seen vs not seen).
  // (2,0): only in the user map. (3,0): only in the prior map.
  user_.Add({0, 0}, 1, 2, 0);
  user_.Add({0, 0}, 2, 0, 2);
  prior_.Add({0, 0}, 11, 3, 0);
  prior_.Add({0, 0}, 12, 0, 1);
  user_.Add({1, 0}, 1, 1, 0);
  user_.Add({1, 0}, 2, 1, 0);
  prior_.Add({1, 0}, 11, 1, 0);
  prior_.Add({1, 0}, 12, 0, 1);
  user_.Add({2, 0}, 1, 1, 0);
  prior_.Add({3, 0}, 11, 1, 0);
  const VisibilityMismatch m = ComputeVisibilityMismatch(user_, prior_, pairs_, 0.4);
  EXPECT_EQ(m.n_common, 2);
  EXPECT_EQ(m.n_marked, 1);
  EXPECT_DOUBLE_EQ(*m.v_ratio(), 0.5);  // eq. 3.11
}

// A base rate is the share of hexagons with evidence where H >= 1/2; a pair
// is usually unseen when its two maps' shares average below one half.
TEST_F(VisibilityMismatchTest, BaseRatesCountHexagonsWithEvidence) {
  user_.Add({0, 0}, 1, 1, 0);  // seen
  user_.Add({1, 0}, 1, 0, 1);  // not seen
  user_.Add({2, 0}, 1, 0, 2);  // not seen
  user_.Add({3, 0}, 1, 1, 1);  // H = 1/2: counts as seen
  user_.Add({4, 0}, 1, 0, 0);  // no evidence: not counted
  EXPECT_DOUBLE_EQ(SeenShare(user_, 1), 0.5);
  EXPECT_DOUBLE_EQ(SeenShare(user_, 7), 1.0);  // no evidence anywhere
  prior_.Add({0, 0}, 11, 0, 1);
  prior_.Add({0, 0}, 12, 1, 0);
  EXPECT_DOUBLE_EQ(SeenShare(prior_, 11), 0.0);
  EXPECT_TRUE(UsuallyUnseen(0.5, 0.0));
  EXPECT_FALSE(UsuallyUnseen(0.5, 0.5));
  EXPECT_FALSE(UsuallyUnseen(1.0, 0.2));
  const std::vector<std::uint8_t> flips = UsuallyUnseenPairs(user_, prior_, pairs_);
  // Pair 2: no evidence for user 2 counts as a share of 1, usually seen.
  EXPECT_EQ(flips, (std::vector<std::uint8_t>{1, 0}));
}

// For a usually unseen pair a hexagon is informative where the transmitter
// is (partly) seen in either map, not where both agree it is not seen; a
// hexagon is marked as before.
TEST_F(VisibilityMismatchTest, AUsuallyUnseenPairIsInformativeWhereItIsSeen) {
  const std::vector<Association> pair{{1, 11}};
  user_.Add({0, 0}, 1, 0, 2);  // both not seen
  prior_.Add({0, 0}, 11, 0, 3);
  user_.Add({1, 0}, 1, 2, 0);  // seen in the user map only
  prior_.Add({1, 0}, 11, 0, 2);
  user_.Add({2, 0}, 1, 3, 0);  // both seen
  prior_.Add({2, 0}, 11, 2, 0);
  const VisibilityMismatch plain = ComputeVisibilityMismatch(user_, prior_, pair, 0.4);
  EXPECT_EQ(plain.n_common, 3);
  EXPECT_EQ(plain.n_marked, 1);
  EXPECT_EQ(plain.n_informative, 2);  // (0,0) and (1,0): not seen somewhere
  const std::vector<std::uint8_t> flipped{1};
  const VisibilityMismatch judged = ComputeVisibilityMismatch(user_, prior_, pair, 0.4, flipped);
  EXPECT_EQ(judged.n_common, 3);
  EXPECT_EQ(judged.n_marked, 1);
  EXPECT_EQ(judged.n_informative, 2);  // (1,0) and (2,0): seen somewhere
  // (0,0) alone: informative as usual, not when usually unseen.
  VisibilityMap user_only{1.0}, prior_only{1.0};
  user_only.Add({0, 0}, 1, 0, 2);
  prior_only.Add({0, 0}, 11, 0, 3);
  EXPECT_EQ(ComputeVisibilityMismatch(user_only, prior_only, pair, 0.4).n_informative, 1);
  EXPECT_EQ(ComputeVisibilityMismatch(user_only, prior_only, pair, 0.4, flipped).n_informative, 0);
  // The same through the rule-based overload (the direct metric's).
  EXPECT_EQ(
      ComputeVisibilityMismatch(user_only, prior_only, pair, MismatchRule{}, flipped).n_informative,
      0);
  EXPECT_EQ(Flipped(kNoEvidence), kNoEvidence);
  EXPECT_EQ(Flipped(0), kFixedRatioOne);
}

TEST_F(VisibilityMismatchTest, ThresholdIsStrictAsInEquation314) {
  user_.Add({0, 0}, 1, 1, 0);    // H = 0.75
  prior_.Add({0, 0}, 11, 0, 1);  // H = 0.25, difference exactly 0.5
  EXPECT_EQ(ComputeVisibilityMismatch(user_, prior_, pairs_, 0.5).n_marked, 1);
  // The comparison is in fixed point (FixedRatio, resolution 1/65534).
  EXPECT_EQ(ComputeVisibilityMismatch(user_, prior_, pairs_, 0.50002).n_marked, 0);
}

TEST(VisibilityBayesFactorTest, WeighsHowOftenEachMapWasThere) {
  const auto bf = [](double a1, double b1, double a2, double b2) {
    return std::exp(LogVisibilityBayesFactor({0, a1, b1}, {0, a2, b2}));
  };
  // Closed forms with Jeffreys' prior: B(3/2, 1/2)^2 / (B(3/2, 3/2) B(1/2, 1/2)) = 2.
  EXPECT_NEAR(bf(1, 0, 0, 1), 2.0, 1e-12);
  EXPECT_NEAR(bf(2, 0, 0, 2), 6.0, 1e-12);
  EXPECT_NEAR(bf(5, 0, 0, 5), 252.0, 1e-9);
  EXPECT_NEAR(bf(1, 0, 1, 0), 2.0 / 3.0, 1e-12);
  // Symmetric in the maps and in seen / not seen.
  EXPECT_NEAR(bf(3, 1, 0.5, 2), bf(0.5, 2, 3, 1), 1e-12);
  EXPECT_NEAR(bf(3, 1, 0.5, 2), bf(1, 3, 2, 0.5), 1e-12);
  // Where eq. 3.14 marks alike (|H_u - H_p| = 0.4 and 0.5), the test tells
  // weak from strong disagreement.
  EXPECT_NEAR(bf(2, 0, 1, 1), 1.2, 1e-12);
  EXPECT_GT(bf(4, 0, 0, 4), 20.0);
}

TEST_F(VisibilityMismatchTest, TheTestMarksByBayesFactorAndCountsLikeTheThreshold) {
  // (0,0): one visit seen against one not seen (BF 2); (1,0): two against
  // two (BF 6); (2,0): agreement; (3,0): not seen in the prior only.
  user_.Add({0, 0}, 1, 1, 0);
  prior_.Add({0, 0}, 11, 0, 1);
  user_.Add({1, 0}, 1, 2, 0);
  prior_.Add({1, 0}, 11, 0, 2);
  user_.Add({2, 0}, 1, 1, 0);
  prior_.Add({2, 0}, 11, 1, 0);
  user_.Add({3, 0}, 1, 1, 0);
  prior_.Add({3, 0}, 12, 0, 1);  // pair 2 has no user counters: takes no part
  const VisibilityMismatch h = ComputeVisibilityMismatch(user_, prior_, pairs_, 0.4);
  EXPECT_EQ(h.n_common, 3);
  EXPECT_EQ(h.n_marked, 2);
  for (const auto& [factor, marked] : {std::pair{1.5, 2}, {1.9, 2}, {2.1, 1}, {5.9, 1}, {6.1, 0}}) {
    const VisibilityMismatch t =
        ComputeVisibilityMismatchByTest(user_, prior_, pairs_, 0.4, factor);
    EXPECT_EQ(t.n_common, h.n_common) << factor;
    EXPECT_EQ(t.n_informative, h.n_informative) << factor;
    EXPECT_EQ(t.n_marked, marked) << factor;
  }
}

// A visibility border one hexagon off: the user sees transmitter 1 in
// (0..2, 0), the prior sees its partner 11 in (0..1, 0) only, so (2, 0)
// disagrees by eq. 3.14 while the prior's neighbour (1, 0) agrees with the
// user there; (5, 0) disagrees in the middle of a region where every
// neighbour disagrees too.
TEST_F(VisibilityMismatchTest, ToleranceForgivesADisagreementThatAShiftOfOneHexagonExplains) {
  for (int q = 0; q <= 2; ++q) user_.Add({q, 0}, 1, 2, 0);
  for (int q = 0; q <= 1; ++q) prior_.Add({q, 0}, 11, 2, 0);
  prior_.Add({2, 0}, 11, 0, 2);
  for (int q = 4; q <= 6; ++q) user_.Add({q, 0}, 1, 0, 2);
  for (int q = 4; q <= 6; ++q) prior_.Add({q, 0}, 11, 2, 0);
  const VisibilityMismatch plain = ComputeVisibilityMismatch(user_, prior_, pairs_, 0.4);
  EXPECT_EQ(plain.n_common, 6);
  EXPECT_EQ(plain.n_marked, 4);  // (2, 0), (4, 0), (5, 0), (6, 0)
  // The rule without tolerance is eq. 3.14.
  EXPECT_EQ(
      ComputeVisibilityMismatch(
          user_, prior_, pairs_,
          MismatchRule{.h_threshold = 0.4, .bayes_factor = std::nullopt, .tolerance_rings = 0}),
      plain);
  const VisibilityMismatch one = ComputeVisibilityMismatch(
      user_, prior_, pairs_,
      MismatchRule{.h_threshold = 0.4, .bayes_factor = std::nullopt, .tolerance_rings = 1});
  EXPECT_EQ(one.n_common, plain.n_common);
  EXPECT_EQ(one.n_informative, plain.n_informative);
  // (2, 0): the prior's (1, 0) and the user's (1, 0) agree with the other
  // map's (2, 0); (4, 0), (5, 0), (6, 0) disagree with every neighbour.
  EXPECT_EQ(one.n_marked, 3);
  // Two rings reach across the gap at (3, 0): the user's (2, 0) sees what
  // the prior's (4, 0) sees, so (4, 0) is forgiven as well.
  const VisibilityMismatch two = ComputeVisibilityMismatch(
      user_, prior_, pairs_,
      MismatchRule{.h_threshold = 0.4, .bayes_factor = std::nullopt, .tolerance_rings = 2});
  EXPECT_EQ(two.n_marked, 2);
}

// The shift tolerance also works with the Bayes-factor test: what is
// forgiven is a neighbour the test finds in agreement.
TEST_F(VisibilityMismatchTest, ToleranceAppliesTheSameTestToTheNeighbours) {
  user_.Add({0, 0}, 1, 2, 0);
  prior_.Add({0, 0}, 11, 0, 2);  // BF 6
  prior_.Add({1, 0}, 11, 1, 1);  // against the user's (0, 0): BF < 2
  const MismatchRule test{.h_threshold = 0.4, .bayes_factor = 3.0, .tolerance_rings = 0};
  EXPECT_EQ(ComputeVisibilityMismatch(user_, prior_, pairs_, test).n_marked, 1);
  MismatchRule tolerant = test;
  tolerant.tolerance_rings = 1;
  EXPECT_EQ(ComputeVisibilityMismatch(user_, prior_, pairs_, tolerant).n_marked, 0);
  tolerant.bayes_factor = 1.1;  // the neighbour now disagrees too
  EXPECT_EQ(ComputeVisibilityMismatch(user_, prior_, pairs_, tolerant).n_marked, 1);
}

TEST(FixedRatioTest, RoundsToTheNearestStepAndKeepsTheEnds) {
  EXPECT_EQ(ToFixedRatio(0.0), 0);
  EXPECT_EQ(ToFixedRatio(1.0), kFixedRatioOne);
  EXPECT_EQ(ToFixedRatio(0.5), kFixedRatioOne / 2);
  EXPECT_EQ(ToFixedRatio(0.5 + 0.4 / kFixedRatioOne), kFixedRatioOne / 2);
  EXPECT_EQ(ToFixedRatio(0.5 + 0.6 / kFixedRatioOne), kFixedRatioOne / 2 + 1);
  EXPECT_EQ(FixedHexRatio(0.0, 0.0), kNoEvidence);
  EXPECT_EQ(FixedHexRatio(1.0, 0.0), ToFixedRatio(0.75));
}

// Differences of H that are exactly H_threshold in real numbers are decided
// alike, as ties (marked), also where doubles would not: 0.7 - 0.3 is
// 0.39999999999999997 in doubles, while 0.9 - 0.5 is 0.4.
TEST(FixedRatioTest, TiesAreDecidedByIntegersNotByDoubleRounding) {
  const FixedThreshold threshold(0.4);
  HexagonComparison a;
  a.AddPair(ToFixedRatio(0.9), ToFixedRatio(0.5), threshold);
  HexagonComparison b;
  b.AddPair(ToFixedRatio(0.7), ToFixedRatio(0.3), threshold);
  EXPECT_TRUE(a.marked);
  EXPECT_TRUE(b.marked);
  HexagonComparison c;
  c.AddPair(ToFixedRatio(0.75), ToFixedRatio(0.3501), threshold);
  EXPECT_FALSE(c.marked);
  EXPECT_TRUE(c.compared);
  HexagonComparison none;
  none.AddPair(kNoEvidence, ToFixedRatio(0.5), threshold);
  EXPECT_FALSE(none.compared);
}

TEST_F(VisibilityMismatchTest, PairsWithoutEvidenceOnOneSideDoNotTakePart) {
  // Cell (0,0): only transmitter 2 known to the user, only 11 to the prior:
  // no pair has evidence on both sides, so the cell is not common.
  user_.Add({0, 0}, 2, 0, 3);
  prior_.Add({0, 0}, 11, 3, 0);
  // Cell (1,0): zero counters are no evidence either.
  user_.Add({1, 0}, 1, 0, 0);
  prior_.Add({1, 0}, 11, 5, 0);
  // Cell (2,0): an unassociated transmitter (3) disagrees but is not compared.
  user_.Add({2, 0}, 1, 2, 0);
  user_.Add({2, 0}, 3, 2, 0);
  prior_.Add({2, 0}, 11, 2, 0);
  const VisibilityMismatch m = ComputeVisibilityMismatch(user_, prior_, pairs_, 0.4);
  EXPECT_EQ(m.n_common, 1);
  EXPECT_EQ(m.n_marked, 0);
}

TEST_F(VisibilityMismatchTest, NoCommonHexagonGivesNoRatio) {
  user_.Add({0, 0}, 1, 1, 0);
  prior_.Add({5, 5}, 11, 1, 0);
  EXPECT_FALSE(ComputeVisibilityMismatch(user_, prior_, pairs_, 0.4).v_ratio().has_value());
}

TEST(VisibilityMismatchPropertyTest, MapAgainstItselfIsZero) {
  std::mt19937 rng(21);
  for (int trial = 0; trial < 20; ++trial) {
    const std::vector<TransmitterId> ids{0, 1, 2, 3};
    const VisibilityMap map = testing::RandomVisibilityMap(rng, 1.0, 200, ids, true);
    std::vector<Association> self;
    for (const TransmitterId id : ids) self.push_back({id, id});
    const VisibilityMismatch m = ComputeVisibilityMismatch(map, map, self, 0.01);
    EXPECT_GT(m.n_common, 0);
    EXPECT_EQ(*m.v_ratio(), 0.0);
  }
}

}  // namespace
}  // namespace fleetmap

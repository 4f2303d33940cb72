#include <vector>

#include <gtest/gtest.h>

#include "core/evaluation/thesis_evaluation.h"

namespace fleetmap {
namespace {

using Candidates = std::vector<CandidateEvidence>;

TEST(EvidenceSeparatesRightTest, NoRightCandidateSeparatesNothing) {
  EXPECT_FALSE(EvidenceSeparatesRight(Candidates{}));
  EXPECT_FALSE(EvidenceSeparatesRight(Candidates{{false, 5, 0}, {false, 4, 2}}));
}

TEST(EvidenceSeparatesRightTest, AWrongCandidateWithoutMarkedHexagonsKeepsThePairAmbiguous) {
  // A symmetric layout: the quarter turn explains as many transmitters and
  // no compared hexagon disagrees with it (or none is compared at all).
  EXPECT_FALSE(EvidenceSeparatesRight(Candidates{{true, 5, 0}, {false, 5, 0}}));
  // ... also when it comes first or explains more.
  EXPECT_FALSE(EvidenceSeparatesRight(Candidates{{false, 6, 1}, {true, 5, 1}}));
}

TEST(EvidenceSeparatesRightTest, MoreMarkedHexagonsOnEveryWrongCandidateSeparates) {
  EXPECT_TRUE(EvidenceSeparatesRight(Candidates{{false, 5, 2}, {true, 5, 1}, {false, 5, 3}}));
}

TEST(EvidenceSeparatesRightTest, FewerAssociationsCountAsLessSupport) {
  // A wrong candidate that explains fewer transmitters needs no marked hexagon.
  EXPECT_TRUE(EvidenceSeparatesRight(Candidates{{false, 4, 0}, {true, 5, 0}}));
  // A right candidate that explains fewer than a clean wrong one does not separate.
  EXPECT_FALSE(EvidenceSeparatesRight(Candidates{{false, 5, 0}, {true, 4, 0}}));
}

TEST(EvidenceSeparatesRightTest, OneSeparatedRightCandidateIsEnough) {
  // The right candidate with the extra association separates; the other
  // right one (one transmitter fewer) would not have.
  EXPECT_TRUE(
      EvidenceSeparatesRight(Candidates{{true, 4, 0}, {false, 5, 0}, {true, 6, 0}, {false, 6, 1}}));
}

TEST(EvidenceSeparatesRightTest, UnassociatedVisibilityCountsOnlyWhenAskedFor) {
  // The quarter turn: no marked hexagon, but two hexagons where it leaves a
  // seen transmitter without a partner.
  const Candidates turned{{true, 5, 0, 0}, {false, 5, 0, 2}};
  EXPECT_FALSE(EvidenceSeparatesRight(turned));
  EXPECT_TRUE(EvidenceSeparatesRight(turned, /*count_unassociated=*/true));
  // Marked and unassociated hexagons add up; a right candidate with more
  // disagreement than a wrong one does not separate.
  EXPECT_TRUE(EvidenceSeparatesRight(Candidates{{true, 5, 1, 0}, {false, 5, 0, 2}}, true));
  EXPECT_FALSE(EvidenceSeparatesRight(Candidates{{true, 5, 0, 3}, {false, 5, 0, 1}}, true));
}

// User map: cells A (0, 0), B (1, 0), C (2, 0); the prior map, in the user
// frame: A, B, D (3, 0). Transmitters 1 (user) and 10 (prior) are the one
// associated pair and seen everywhere; 2 (user) and 20 (prior) are unpaired.
TEST(UnassociatedSeenHexagonsTest, CountsSharedHexagonsWhereAnUnpairedTransmitterIsSeen) {
  VisibilityMap user(1.0), prior(1.0);
  for (const HexCell c : {HexCell{0, 0}, HexCell{1, 0}, HexCell{2, 0}}) user.Add(c, 1, 4.0, 0.0);
  for (const HexCell c : {HexCell{0, 0}, HexCell{1, 0}, HexCell{3, 0}}) prior.Add(c, 10, 4.0, 0.0);
  user.Add({0, 0}, 2, 3.0, 0.0);    // A: the user sees 2, the prior was there: counts
  user.Add({1, 0}, 2, 0.0, 3.0);    // B: the user does not see 2 there
  prior.Add({1, 0}, 20, 3.0, 0.0);  // B: the prior sees 20, the user was there: counts
  user.Add({2, 0}, 2, 3.0, 0.0);    // C: the prior was never there
  prior.Add({3, 0}, 20, 3.0, 0.0);  // D: the user was never there
  const std::vector<Association> paired = {{1, 10}};
  EXPECT_EQ(UnassociatedSeenHexagons(user, prior, paired, 0.4), 2);
  // Once 2 and 20 are paired too, nothing is left unpaired.
  const std::vector<Association> both = {{1, 10}, {2, 20}};
  EXPECT_EQ(UnassociatedSeenHexagons(user, prior, both, 0.4), 0);
  // Barely seen (H below 1 - H_threshold) is not seen.
  VisibilityMap faint(1.0);
  faint.Add({0, 0}, 1, 4.0, 0.0);
  faint.Add({0, 0}, 2, 1.0, 1.0);
  EXPECT_EQ(UnassociatedSeenHexagons(faint, prior, paired, 0.4), 0);
}

}  // namespace
}  // namespace fleetmap

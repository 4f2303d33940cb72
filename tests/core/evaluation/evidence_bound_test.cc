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
  EXPECT_TRUE(EvidenceSeparatesRight(
      Candidates{{true, 4, 0}, {false, 5, 0}, {true, 6, 0}, {false, 6, 1}}));
}

}  // namespace
}  // namespace fleetmap

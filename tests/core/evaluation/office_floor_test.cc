// The wrong merge that made the outsupported rule (docs/evaluation.md, "A
// scene without symmetry"): on the shipped office floor, seed 1, the maps of
// tracks 2 and 4 at 1 m hexagons. Real Channel-SLAM maps, built as
// fleetmap eval built them then (the filter's defaults until 2026-12-24).

#include <gtest/gtest.h>

#include "core/matching/map_matcher.h"
#include "core/scenario/scenario.h"
#include "tests/testing/test_maps.h"

namespace fleetmap {
namespace {

TEST(OfficeFloorTest, TheOutsupportedRuleRefusesTheWronglyTurnedMerge) {
  const MatchingOptions shipped = testing::ShippedMatchingOptions("matching-informative");
  ASSERT_GT(shipped.outsupported_distance_m, 0.0);
  const testing::TrackPair maps = testing::BuildTrackPair(
      testing::ShippedScenario("office_floor"), 2, 4, testing::SlamDefaultsUntil20261224());
  const HybridMap& user = maps.User1m();
  const HybridMap& prior = maps.Prior1m();

  // Without the rule (as shipped until 2026-12-17, when
  // informative_by_base_rate was not yet either) a candidate turned far from
  // the truth passes the check stage and is merged.
  MatchingOptions without = shipped;
  without.outsupported_distance_m = 0.0;
  without.informative_by_base_rate = false;
  const auto before = MatchMaps(user, prior, without);
  ASSERT_TRUE(before) << before.error();
  ASSERT_EQ(before->verdict, MatchVerdict::kMerged) << before->reason;
  EXPECT_GT(maps.TurnDeg(*before), 90.0);
  const std::size_t wrong = *before->accepted_candidate;

  // With it, that candidate is refused (another one elsewhere pairs more
  // transmitters) and nothing turned is merged.
  const auto after = MatchMaps(user, prior, shipped);
  ASSERT_TRUE(after) << after.error();
  ASSERT_GT(after->tried.size(), wrong);
  EXPECT_EQ(after->tried[wrong].outcome, CheckOutcome::kRejectedOutsupported);
  if (after->verdict == MatchVerdict::kMerged) {
    EXPECT_LT(maps.TurnDeg(*after), 5.0);
  }

  // Judging informativeness against the base rate (since 2026-12-18) alone
  // refuses it too: its informative hexagons were those where transmitters
  // that both maps rarely see are not seen.
  MatchingOptions base_rate_only = without;
  base_rate_only.informative_by_base_rate = true;
  const auto alone = MatchMaps(user, prior, base_rate_only);
  ASSERT_TRUE(alone) << alone.error();
  ASSERT_GT(alone->tried.size(), wrong);
  EXPECT_GE(before->tried[wrong].mismatch.n_informative, shipped.min_informative_cells);
  EXPECT_LT(alone->tried[wrong].mismatch.n_informative, shipped.min_informative_cells);
  EXPECT_EQ(alone->tried[wrong].mismatch.n_marked, before->tried[wrong].mismatch.n_marked);
  if (alone->verdict == MatchVerdict::kMerged) {
    EXPECT_LT(maps.TurnDeg(*alone), 5.0);
  }
}

// The office floor walked in long tours (config/scenarios/office_tours.txtpb,
// docs/evaluation.md "Long walks"): tours 1 and 3 of seed 1 at 1 m share 16
// hexagons under the truth, a quarter of them marked. The informative rule's
// V_threshold 0.1 rejects every candidate; the separated selection merges
// the right one.
TEST(OfficeToursTest, TheSeparatedSelectionMergesWhatTheAbsoluteThresholdRejects) {
  const Scenario tours = testing::ShippedScenario("office_tours");
  // The same floor: walls, obstacles, transmitters and walkable area equal.
  testing::ExpectSameWorld(tours, testing::ShippedScenario("office_floor"));

  const MatchingOptions informative = testing::ShippedMatchingOptions("matching-informative");
  const MatchingOptions separated = testing::ShippedMatchingOptions("matching-separated");
  const testing::TrackPair maps = testing::BuildTrackPair(tours, 1, 3);
  const HybridMap& user = maps.User1m();
  const HybridMap& prior = maps.Prior1m();
  const Rigid2d& truth = maps.truth;

  const auto absolute = MatchMaps(user, prior, informative);
  ASSERT_TRUE(absolute) << absolute.error();
  EXPECT_EQ(absolute->verdict, MatchVerdict::kRejected) << absolute->reason;

  const auto relative = MatchMaps(user, prior, separated);
  ASSERT_TRUE(relative) << relative.error();
  ASSERT_EQ(relative->verdict, MatchVerdict::kMerged) << relative->reason;
  EXPECT_LT(maps.TurnDeg(*relative), 2.0);
  EXPECT_LT((relative->user_from_prior.translation() - truth.translation()).norm(), 1.0);
  EXPECT_GT(*relative->mismatch.v_ratio(), 0.1);  // above the absolute threshold
}

}  // namespace
}  // namespace fleetmap

// The symmetric room walked in long tours (config/scenarios/room_tours.txtpb,
// docs/evaluation.md "The room walked in long tours"): the same room as
// config/scenarios/symmetric_room.txtpb, and the wrong merge that made
// informative_by_base_rate. Real Channel-SLAM maps, built as fleetmap eval
// builds them.

#include <gtest/gtest.h>

#include "core/matching/map_matcher.h"
#include "core/scenario/scenario.h"
#include "tests/testing/test_maps.h"

namespace fleetmap {
namespace {

TEST(RoomToursTest, IsTheSymmetricRoom) {
  const Scenario room = testing::ShippedScenario("symmetric_room");
  const Scenario tours = testing::ShippedScenario("room_tours");
  testing::ExpectSameWorld(tours, room);
  // 14 tracks, as the room's, of at least 30 m (the room's: 4 to 39 m) and
  // together more than twice as long.
  ASSERT_EQ(tours.tracks.size(), 14u);
  double walks = 0.0, tour_total = 0.0;
  for (const ScenarioTrack& t : room.tracks) walks += t.LengthM();
  for (const ScenarioTrack& t : tours.tracks) {
    EXPECT_GE(t.LengthM(), 30.0) << t.name;
    tour_total += t.LengthM();
  }
  EXPECT_GT(tour_total, 2.0 * walks);
}

// Tracks 2 ("rows") and 10 ("spiral") of seed 1 at 1 m, the standard
// method with NT = 2: without informative_by_base_rate a candidate
// turned by a quarter turn passes the check stage. Its informative hexagons
// were those where vTx5 and vTx6, which both maps rarely see, are not seen;
// judged against their base rate they are not, and no turned candidate is
// merged.
TEST(RoomToursTest, TheBaseRateRefusesTheQuarterTurnedMerge) {
  const MatchingOptions shipped = testing::ShippedMatchingOptions("matching-informative");
  ASSERT_TRUE(shipped.informative_by_base_rate);
  const testing::TrackPair maps =
      testing::BuildTrackPair(testing::ShippedScenario("room_tours"), 2, 10);
  const HybridMap& user = maps.User1m();
  const HybridMap& prior = maps.Prior1m();
  MatchingOptions before = shipped;
  before.nt = 2;
  before.informative_by_base_rate = false;
  const auto turned = MatchMaps(user, prior, before);
  ASSERT_TRUE(turned) << turned.error();
  ASSERT_EQ(turned->verdict, MatchVerdict::kMerged) << turned->reason;
  EXPECT_GT(maps.TurnDeg(*turned), 80.0);
  const std::size_t wrong = *turned->accepted_candidate;

  MatchingOptions now = before;
  now.informative_by_base_rate = true;
  const auto judged = MatchMaps(user, prior, now);
  ASSERT_TRUE(judged) << judged.error();
  ASSERT_GT(judged->tried.size(), wrong);
  EXPECT_LT(judged->tried[wrong].mismatch.n_informative, now.min_informative_cells);
  EXPECT_EQ(judged->tried[wrong].mismatch.n_marked, turned->tried[wrong].mismatch.n_marked);
  if (judged->verdict == MatchVerdict::kMerged) {
    EXPECT_LT(maps.TurnDeg(*judged), 10.0);
  }
}

}  // namespace
}  // namespace fleetmap

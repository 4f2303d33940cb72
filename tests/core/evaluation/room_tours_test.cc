// The symmetric room walked in long tours (config/scenarios/room_tours.txtpb,
// docs/evaluation.md "The room walked in long tours"): the same room as
// config/scenarios/symmetric_room.txtpb, and the wrong merge that made
// informative_by_base_rate. Real Channel-SLAM maps, built as fleetmap eval
// builds them. And the room at the thesis' scale
// (config/scenarios/symmetric_room_22m.txtpb).

#include <algorithm>
#include <vector>

#include <gtest/gtest.h>

#include "core/matching/map_matcher.h"
#include "core/scenario/scenario.h"
#include "core/scenario/scenario_geometry.h"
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

// Every coordinate of the room times the factor.
Scenario Scaled(Scenario s, double factor) {
  for (ScenarioSegment& w : s.segments) {
    w.a *= factor;
    w.b *= factor;
  }
  for (auto& polygon : s.obstacles) {
    for (Eigen::Vector2d& v : polygon) v *= factor;
  }
  for (ScenarioTransmitter& t : s.transmitters) t.position *= factor;
  for (Eigen::Vector2d& v : s.walkable_area) v *= factor;
  for (ScenarioTrack& t : s.tracks) {
    for (Eigen::Vector2d& v : t.waypoints) v *= factor;
  }
  return s;
}

// Thesis 4.2.2: about 40 hexagons of 2 m cover the thesis' room; the
// shipped room's true map has half as many, the 22 m room's about 40, and
// it is the shipped room scaled, tracks and all (1.375 scales the shipped
// coordinates exactly).
TEST(RoomAtTheThesisScaleTest, IsTheRoomScaledToFortyHexagonsOfTwoMetres) {
  const Scenario room = testing::ShippedScenario("symmetric_room");
  const Scenario large = testing::ShippedScenario("symmetric_room_22m");
  const Scenario scaled = Scaled(room, 1.375);
  testing::ExpectSameWorld(large, scaled);
  ASSERT_EQ(large.tracks.size(), scaled.tracks.size());
  for (std::size_t i = 0; i < large.tracks.size(); ++i) {
    EXPECT_EQ(large.tracks[i].id, scaled.tracks[i].id);
    EXPECT_EQ(large.tracks[i].waypoints, scaled.tracks[i].waypoints) << large.tracks[i].name;
    EXPECT_EQ(large.tracks[i].speed_mps, 1.0);
  }
  const auto hexagons = [](const Scenario& s) {
    return ScenarioGeometry(s).TrueMap(2.0).visibility.num_cells();
  };
  EXPECT_NEAR(static_cast<double>(hexagons(large)), 40.0, 3.0);
  EXPECT_LT(hexagons(room), 25u);
}

// Tracks 2 ("rows") and 10 ("spiral") of seed 1 at 1 m (maps of the
// filter's defaults until 2026-12-24), the standard
// method with NT = 2: without informative_by_base_rate a candidate
// turned by a quarter turn passes the check stage. Its informative hexagons
// were those where vTx5 and vTx6, which both maps rarely see, are not seen;
// judged against their base rate they are not, and no turned candidate is
// merged.
TEST(RoomToursTest, TheBaseRateRefusesTheQuarterTurnedMerge) {
  const MatchingOptions shipped = testing::ShippedMatchingOptions("matching-informative");
  ASSERT_TRUE(shipped.informative_by_base_rate);
  const testing::TrackPair maps = testing::BuildTrackPair(testing::ShippedScenario("room_tours"), 2,
                                                          10, testing::SlamDefaultsUntil20261224());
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

// Tracks 4 ("diamond and square") and 6 ("zigzag and back") of seed 1 at
// 1 m (maps of the filter's defaults until 2026-12-24), the merger's
// matching of that time (config/matching-separated-clear.txtpb): the candidate that scores highest
// (6 agreeing informative hexagons, the least the rule asks) is turned by a half turn, and the full
// match refuses it for want of a lead over the candidates elsewhere. Had an
// earlier revision merged on it, the merger's fast path re-verifies it:
// alone it passes, which is what the fast path asked until 2026-12-18; with
// the earlier match's rivals judged beside it (RivalAssociations), it is
// refused as the full match refuses it.
TEST(RoomToursTest, TheFastPathAsksForTheLeadAsTheFullMatchDoes) {
  const MatchingOptions merger = testing::ShippedMatchingOptions("matching-separated-clear");
  ASSERT_EQ(merger.selection, MatchingOptions::Selection::kSeparated);
  const testing::TrackPair maps = testing::BuildTrackPair(testing::ShippedScenario("room_tours"), 4,
                                                          6, testing::SlamDefaultsUntil20261224());
  const HybridMap& user = maps.User1m();
  const HybridMap& prior = maps.Prior1m();
  const auto full = MatchMaps(user, prior, merger);
  ASSERT_TRUE(full) << full.error();
  ASSERT_EQ(full->verdict, MatchVerdict::kRejected) << full->reason;
  const auto top =
      std::ranges::find(full->tried, CheckOutcome::kRejectedNotSeparated, &CandidateCheck::outcome);
  ASSERT_NE(top, full->tried.end()) << full->reason;
  const MatchCandidate& wrong = full->candidates[top->candidate_index];
  EXPECT_GE(top->mismatch.n_informative - top->mismatch.n_marked, merger.separation_min_score);

  const auto alone = VerifyMatch(user, prior, wrong.associations, merger);
  ASSERT_TRUE(alone) << alone.error();
  ASSERT_EQ(alone->verdict, MatchVerdict::kMerged) << alone->reason;
  EXPECT_EQ(alone->tried.size(), 1u);
  EXPECT_GT(maps.TurnDeg(*alone), 170.0);

  // The match as if an earlier revision had merged on that candidate.
  MatchResult earlier = *full;
  earlier.verdict = MatchVerdict::kMerged;
  earlier.accepted_candidate = top->candidate_index;
  earlier.user_from_prior = wrong.user_from_prior;
  earlier.associations = wrong.associations;
  const auto rivals = RivalAssociations(earlier, prior.transmitters, merger.separation_distance_m);
  ASSERT_FALSE(rivals.empty());
  for (const std::vector<Association>& r : rivals) {
    EXPECT_GE(r.size(), wrong.associations.size());
  }
  const auto judged = VerifyMatch(user, prior, wrong.associations, merger, {}, rivals);
  ASSERT_TRUE(judged) << judged.error();
  EXPECT_EQ(judged->verdict, MatchVerdict::kRejected) << judged->reason;
  EXPECT_GT(judged->tried.size(), 1u);
  EXPECT_EQ(judged->tried[0].outcome, CheckOutcome::kRejectedNotSeparated) << judged->reason;
  EXPECT_FALSE(judged->accepted_candidate);
  // A match that did not merge has no rivals.
  EXPECT_TRUE(RivalAssociations(*full, prior.transmitters, 2.0).empty());
}

}  // namespace
}  // namespace fleetmap

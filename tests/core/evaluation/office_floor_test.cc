// The wrong merge that made the outsupported rule (docs/evaluation.md, "A
// scene without symmetry"): on the shipped office floor, seed 1, the maps of
// tracks 2 and 4 at 1 m hexagons. Real Channel-SLAM maps, built as
// fleetmap eval builds them.
#include <cmath>
#include <numbers>

#include <gtest/gtest.h>

#include "core/evaluation/thesis_evaluation.h"
#include "core/io/options_file.h"
#include "core/matching/map_matcher.h"
#include "core/scenario/scenario.h"
#include "core/scenario/scenario_geometry.h"

namespace fleetmap {
namespace {

TEST(OfficeFloorTest, TheOutsupportedRuleRefusesTheWronglyTurnedMerge) {
  const auto scenario =
      ReadScenarioFile(FLEETMAP_SOURCE_DIR "/config/scenarios/office_floor.txtpb");
  ASSERT_TRUE(scenario) << scenario.error();
  const auto shipped =
      ReadMatchingOptionsFile(FLEETMAP_SOURCE_DIR "/config/matching-informative.txtpb");
  ASSERT_TRUE(shipped) << shipped.error();
  ASSERT_GT(shipped->outsupported_distance_m, 0.0);
  const ScenarioGeometry geometry(*scenario);
  const ThesisEvaluationOptions options;  // seed 1, hexagons of 2, 1 and 0.5 m
  ASSERT_EQ(options.slam.hex_sides_m[1], 1.0);
  const auto track = [&](std::uint32_t id) {
    const ScenarioTrack* t = scenario->FindTrack(id);
    if (t == nullptr) {
      ADD_FAILURE() << "no track " << id;
      return EvaluationMap{};
    }
    return BuildTrackMap(geometry, *t, options);
  };
  const EvaluationMap user = track(2);
  const EvaluationMap prior = track(4);
  ASSERT_EQ(user.per_hex.size(), 3u);
  ASSERT_EQ(prior.per_hex.size(), 3u);
  const Rigid2d truth = user.world_from_map.inverse() * prior.world_from_map;
  const auto turn_deg = [&truth](const MatchResult& r) {
    return std::abs(NormalizeAngle(r.user_from_prior.angle() - truth.angle())) * 180.0 /
           std::numbers::pi;
  };

  // Without the rule (as shipped until 2026-12-17) a candidate turned far
  // from the truth passes the check stage and is merged.
  MatchingOptions without = *shipped;
  without.outsupported_distance_m = 0.0;
  const auto before = MatchMaps(user.per_hex[1], prior.per_hex[1], without);
  ASSERT_TRUE(before) << before.error();
  ASSERT_EQ(before->verdict, MatchVerdict::kMerged) << before->reason;
  EXPECT_GT(turn_deg(*before), 90.0);
  const std::size_t wrong = *before->accepted_candidate;

  // With it, that candidate is refused (another one elsewhere pairs more
  // transmitters) and nothing turned is merged.
  const auto after = MatchMaps(user.per_hex[1], prior.per_hex[1], *shipped);
  ASSERT_TRUE(after) << after.error();
  ASSERT_GT(after->tried.size(), wrong);
  EXPECT_EQ(after->tried[wrong].outcome, CheckOutcome::kRejectedOutsupported);
  if (after->verdict == MatchVerdict::kMerged) {
    EXPECT_LT(turn_deg(*after), 5.0);
  }
}

// The office floor walked in long tours (config/scenarios/office_tours.txtpb,
// docs/evaluation.md "Long walks"): tours 1 and 3 of seed 1 at 1 m share 16
// hexagons under the truth, a quarter of them marked. The informative rule's
// V_threshold 0.1 rejects every candidate; the separated selection merges
// the right one.
TEST(OfficeToursTest, TheSeparatedSelectionMergesWhatTheAbsoluteThresholdRejects) {
  const auto floor = ReadScenarioFile(FLEETMAP_SOURCE_DIR "/config/scenarios/office_floor.txtpb");
  const auto tours = ReadScenarioFile(FLEETMAP_SOURCE_DIR "/config/scenarios/office_tours.txtpb");
  ASSERT_TRUE(floor) << floor.error();
  ASSERT_TRUE(tours) << tours.error();
  // The same floor: walls, obstacles and transmitters equal.
  ASSERT_EQ(tours->segments.size(), floor->segments.size());
  for (std::size_t i = 0; i < floor->segments.size(); ++i) {
    EXPECT_EQ(tours->segments[i].a, floor->segments[i].a) << i;
    EXPECT_EQ(tours->segments[i].b, floor->segments[i].b) << i;
    EXPECT_EQ(tours->segments[i].reflecting, floor->segments[i].reflecting) << i;
  }
  EXPECT_EQ(tours->obstacles, floor->obstacles);
  ASSERT_EQ(tours->transmitters.size(), floor->transmitters.size());
  for (std::size_t i = 0; i < floor->transmitters.size(); ++i) {
    EXPECT_EQ(tours->transmitters[i].position, floor->transmitters[i].position) << i;
  }

  const auto informative =
      ReadMatchingOptionsFile(FLEETMAP_SOURCE_DIR "/config/matching-informative.txtpb");
  const auto separated =
      ReadMatchingOptionsFile(FLEETMAP_SOURCE_DIR "/config/matching-separated.txtpb");
  ASSERT_TRUE(informative) << informative.error();
  ASSERT_TRUE(separated) << separated.error();
  const ScenarioGeometry geometry(*tours);
  const ThesisEvaluationOptions options;
  const EvaluationMap user = BuildTrackMap(geometry, *tours->FindTrack(1), options);
  const EvaluationMap prior = BuildTrackMap(geometry, *tours->FindTrack(3), options);
  ASSERT_EQ(user.per_hex.size(), 3u);
  ASSERT_EQ(prior.per_hex.size(), 3u);
  const Rigid2d truth = user.world_from_map.inverse() * prior.world_from_map;

  const auto absolute = MatchMaps(user.per_hex[1], prior.per_hex[1], *informative);
  ASSERT_TRUE(absolute) << absolute.error();
  EXPECT_EQ(absolute->verdict, MatchVerdict::kRejected) << absolute->reason;

  const auto relative = MatchMaps(user.per_hex[1], prior.per_hex[1], *separated);
  ASSERT_TRUE(relative) << relative.error();
  ASSERT_EQ(relative->verdict, MatchVerdict::kMerged) << relative->reason;
  EXPECT_LT(std::abs(NormalizeAngle(relative->user_from_prior.angle() - truth.angle())) * 180.0 /
                std::numbers::pi,
            2.0);
  EXPECT_LT((relative->user_from_prior.translation() - truth.translation()).norm(), 1.0);
  EXPECT_GT(*relative->mismatch.v_ratio(), 0.1);  // above the absolute threshold
}

}  // namespace
}  // namespace fleetmap

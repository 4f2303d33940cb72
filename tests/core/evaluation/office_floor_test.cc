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

}  // namespace
}  // namespace fleetmap

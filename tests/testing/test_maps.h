#ifndef FLEETMAP_TESTS_TESTING_TEST_MAPS_H_
#define FLEETMAP_TESTS_TESTING_TEST_MAPS_H_

#include <cmath>
#include <random>
#include <string>
#include <vector>

#include <gmock/gmock.h>

#include "core/evaluation/thesis_evaluation.h"
#include "core/map/hybrid_map.h"
#include "core/matching/map_matcher.h"
#include "core/matching/matching_options.h"
#include "core/scenario/scenario.h"
#include "core/simulation/synthetic_maps.h"
#include "core/transform/rigid2d.h"

namespace fleetmap::testing {

// Synthetic maps live in core (benchmarks use them too).
using fleetmap::AgentView;
using fleetmap::RandomRigid;
using fleetmap::RandomWorldMap;

// A random visibility map: num_cells distinct cells within a disc around the
// origin, each with counters for every id in ids (some cells may skip some
// ids when sparse is true). Counters are small non-negative numbers.
VisibilityMap RandomVisibilityMap(std::mt19937& rng, double hex_side_m, int num_cells,
                                  const std::vector<TransmitterId>& ids, bool sparse);

// A scenario shipped in config/scenarios (name without extension); a load
// error fails the calling test.
Scenario ShippedScenario(const std::string& name);
// config/NAME.txtpb read as matching options (the test fails if it does
// not load; the defaults are returned then).
MatchingOptions ShippedMatchingOptions(const std::string& name);

// Channel-SLAM's first defaults, until 2026-12-24: no regularized
// resampling, 200 particles for a new transmitter (docs/slam.md,
// "Regularized resampling"), no counting before a transmitter's first
// sighting (docs/method.md, "Counting visibility"). The maps that regression
// tests of that time were found on.
ChannelSlamOptions SlamDefaultsUntil20261224();

// The maps of two tracks of a scenario as fleetmap eval builds them (seed
// 1, hexagons of 2, 1 and 0.5 m: per_hex[1] is 1 m; `slam` the filter's
// options, the defaults unless given), and the true transform between their
// frames.
struct TrackPair {
  EvaluationMap user, prior;
  Rigid2d truth;  // user_from_prior
  // How far a match's rotation is from the truth's, in degrees.
  double TurnDeg(const MatchResult& match) const;
  // The maps at 1 m hexagons (ThesisEvaluationOptions' second size).
  const HybridMap& User1m() const { return user.per_hex.at(1); }
  const HybridMap& Prior1m() const { return prior.per_hex.at(1); }
};
TrackPair BuildTrackPair(const Scenario& scenario, std::uint32_t user_track,
                         std::uint32_t prior_track,
                         const ChannelSlamOptions& slam = ThesisEvaluationOptions{}.slam);

// Expects two scenarios to be the same world: walls, obstacles, transmitters
// and walkable area equal (a scene shipped twice with other tracks).
void ExpectSameWorld(const Scenario& a, const Scenario& b);

// Matches a Rigid2d whose angle and translation are within tolerances.
MATCHER_P3(IsNearlyRigid, expected, max_angle_rad, max_translation_m,
           "is within the tolerances of the expected transform") {
  const double dangle = std::abs(NormalizeAngle(arg.angle() - expected.angle()));
  const double dt = (arg.translation() - expected.translation()).norm();
  *result_listener << "angle error " << dangle << " rad, translation error " << dt << " m";
  return dangle <= max_angle_rad && dt <= max_translation_m;
}

}  // namespace fleetmap::testing

#endif  // FLEETMAP_TESTS_TESTING_TEST_MAPS_H_

#ifndef FLEETMAP_TESTS_TESTING_TEST_MAPS_H_
#define FLEETMAP_TESTS_TESTING_TEST_MAPS_H_

#include <cmath>
#include <random>
#include <string>
#include <vector>

#include <gmock/gmock.h>

#include "core/map/hybrid_map.h"
#include "core/scenario/scenario.h"
#include "core/transform/rigid2d.h"

namespace fleetmap::testing {

// A random visibility map: num_cells distinct cells within a disc around the
// origin, each with counters for every id in ids (some cells may skip some
// ids when sparse is true). Counters are small non-negative numbers.
VisibilityMap RandomVisibilityMap(std::mt19937& rng, double hex_side_m, int num_cells,
                                  const std::vector<TransmitterId>& ids, bool sparse);

// A hybrid map whose transmitters are placed at random (no symmetry, pairwise
// distances at least min_separation_m) inside a square of half-size extent_m,
// with visibility counters derived from a per-transmitter visibility region
// (a half-plane through a random point), sampled over all cells of the walked
// disc of radius walk_radius_m.
HybridMap RandomWorldMap(std::mt19937& rng, int num_transmitters, double extent_m,
                         double min_separation_m, double walk_radius_m, double hex_side_m);

// The world as agent `id` maps it: the first `fraction` of the world's cells
// (cumulative, like a growing SLAM map), in the agent's own frame.
HybridMap AgentView(const HybridMap& world, const Rigid2d& agent_from_world, const std::string& id,
                    std::uint64_t revision, double fraction);

// A scenario shipped in config/scenarios (name without extension); a load
// error fails the calling test.
Scenario ShippedScenario(const std::string& name);

// A random rigid transform: angle uniform over the circle, translation
// uniform in [-max_translation_m, max_translation_m]^2.
Rigid2d RandomRigid(std::mt19937& rng, double max_translation_m);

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

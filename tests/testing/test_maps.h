#ifndef FLEETMAP_TESTS_TESTING_TEST_MAPS_H_
#define FLEETMAP_TESTS_TESTING_TEST_MAPS_H_

#include <cmath>
#include <random>
#include <string>
#include <vector>

#include <gmock/gmock.h>

#include "core/map/hybrid_map.h"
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

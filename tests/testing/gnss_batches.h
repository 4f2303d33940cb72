#ifndef FLEETMAP_TESTS_TESTING_GNSS_BATCHES_H_
#define FLEETMAP_TESTS_TESTING_GNSS_BATCHES_H_

#include <cstdint>
#include <set>
#include <string>
#include <vector>

#include "core/occupancy/joint_occupancy.h"

namespace fleetmap::testing {

// The simulated logs of the named receivers of the shipped city block
// (config/gnss/city_block.txtpb) as the GNSS readings batches their agents
// would publish (every usable epoch, the mapper's default options), in the
// scene's order, each with the given revision and the scene's ENU frame.
std::vector<occupancy::GnssReadingsBatch> CityBlockBatches(const std::set<std::string>& receivers,
                                                           std::uint64_t revision);

}  // namespace fleetmap::testing

#endif  // FLEETMAP_TESTS_TESTING_GNSS_BATCHES_H_

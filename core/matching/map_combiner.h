#ifndef FLEETMAP_CORE_MATCHING_MAP_COMBINER_H_
#define FLEETMAP_CORE_MATCHING_MAP_COMBINER_H_

#include <span>
#include <vector>

#include <absl/container/flat_hash_map.h>

#include "core/map/hybrid_map.h"

namespace fleetmap {

// Merges two estimates of the same transmitter, both in the same frame
// (3.3.1.1 step 5). With a particle cloud on both sides, the clouds are
// united, each carrying half the mass, and thinned by merging the particles
// of every square cell of particle_grid_m into one at their weighted mean
// (a deterministic grid resampling, 2.2.3); mean and covariance then follow
// the cloud. Otherwise the Gaussian estimates are fused (product of
// Gaussians) and any cloud is dropped. The id, and the clock offset when
// present, are a's.
Transmitter MergeTransmitters(const Transmitter& a, const Transmitter& b, double particle_grid_m);

// Merges particles within one square cell of side grid_m into one particle at
// their weighted mean carrying their summed weight. Total weight and the
// weighted mean of the cloud are preserved. Output ordered by cell.
std::vector<Particle> ThinParticles(std::span<const Particle> particles, double grid_m);

// The id every prior transmitter gets in the combined map: the associated
// user id, or a new id from user.NextFreeId() in prior id order.
absl::flat_hash_map<TransmitterId, TransmitterId> CombinedIdsFromPrior(
    const HybridMap& user, const HybridMap& prior, std::span<const Association> associations);

// The combined map of thesis 3.3.2 step 4, in the user frame: the prior map
// is moved by user_from_prior; associated transmitters are merged; prior
// transmitters without association are added under new ids
// (CombinedIdsFromPrior); the prior hexagon map, with its
// transmitter ids renamed accordingly, is added to the user's (eqs. 3.15,
// 3.16). Metadata is the user map's, creation time the later one.
HybridMap CombineMaps(const HybridMap& user, const HybridMap& prior, const Rigid2d& user_from_prior,
                      std::span<const Association> associations, double particle_grid_m);

}  // namespace fleetmap

#endif  // FLEETMAP_CORE_MATCHING_MAP_COMBINER_H_

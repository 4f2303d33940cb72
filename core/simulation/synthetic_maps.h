#ifndef FLEETMAP_CORE_SIMULATION_SYNTHETIC_MAPS_H_
#define FLEETMAP_CORE_SIMULATION_SYNTHETIC_MAPS_H_

#include <cstdint>
#include <random>
#include <string>

#include "core/map/hybrid_map.h"
#include "core/transform/rigid2d.h"

// Synthetic hybrid maps without a scenario, for tests and benchmarks of
// matching and merging at any size.
namespace fleetmap {

// A hybrid map whose transmitters are placed at random (no symmetry, pairwise
// distances at least min_separation_m) inside a square of half-size extent_m,
// with visibility counters derived from a per-transmitter visibility region
// (a half-plane through a random point), sampled over all cells of the walked
// disc of radius walk_radius_m. With num_bounded >= 0 only the first
// num_bounded transmitters have such a region; the others are seen in every
// cell (the same random draws either way).
HybridMap RandomWorldMap(std::mt19937& rng, int num_transmitters, double extent_m,
                         double min_separation_m, double walk_radius_m, double hex_side_m,
                         int num_bounded = -1);

// The world as agent `id` maps it: the first `fraction` of the world's cells
// (cumulative, like a growing SLAM map), in the agent's own frame.
HybridMap AgentView(const HybridMap& world, const Rigid2d& agent_from_world, const std::string& id,
                    std::uint64_t revision, double fraction);

// A random rigid transform: angle uniform over the circle, translation
// uniform in [-max_translation_m, max_translation_m]^2.
Rigid2d RandomRigid(std::mt19937& rng, double max_translation_m);

}  // namespace fleetmap

#endif  // FLEETMAP_CORE_SIMULATION_SYNTHETIC_MAPS_H_

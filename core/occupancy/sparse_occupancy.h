#ifndef FLEETMAP_CORE_OCCUPANCY_SPARSE_OCCUPANCY_H_
#define FLEETMAP_CORE_OCCUPANCY_SPARSE_OCCUPANCY_H_

// Occupancy maps as agents share them (DDS topic fleetmap/occupancy_map,
// issue 5): sparse voxels on the lattice of multiples of the resolution in
// a named ENU frame, with the log-odds of occupancy; and their fusion by the
// merger: the agents' evidence (log-odds minus each agent's prior) summed,
// the prior counted once.

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "core/common/result.h"
#include "core/occupancy/log_odds_map.h"
#include "core/occupancy/voxel_grid.h"

namespace fleetmap::occupancy {

struct VoxelKey {
  std::int32_t ix = 0, iy = 0, iz = 0;  // centre = (i + 0.5) * resolution_m
  friend bool operator==(const VoxelKey&, const VoxelKey&) = default;
  friend auto operator<=>(const VoxelKey&, const VoxelKey&) = default;
};

struct SparseOccupancyMap {
  std::string agent_id;
  std::string frame_id;  // "enu:LAT,LON,H" (EnuFrameId)
  std::uint64_t revision = 0;
  double resolution_m = 0.0;
  float prior_log_odds = 0.0f;
  std::vector<VoxelKey> keys;  // ascending, unique
  std::vector<float> log_odds;

  // Errors name the agent and the field: resolution <= 0 or not finite, an
  // empty frame id, lengths that differ, non-finite log-odds, keys not
  // ascending or repeated.
  Status Validate() const;
};

// "enu:48.1370000,11.5750000,560.000": the ENU frame about a geodetic origin.
std::string EnuFrameId(double latitude_deg, double longitude_deg, double height_m);

// The lattice offset of a grid whose origin lies on multiples of its cell
// size (LatticeGrid); FLEETMAP_CHECKs that it does.
VoxelKey LatticeOffset(const VoxelGrid& grid);

// A grid over [lo, hi] (ENU, metres) with its origin on the lattice of
// multiples of cell_m, so that the voxels of agents with the same frame and
// resolution coincide.
VoxelGrid LatticeGrid(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, double cell_m);

// Probabilities of grid cells (a lattice grid) as a sparse map; they are
// kept within [kMinSparseProbability, 1 - kMinSparseProbability] so that
// every log-odds is finite.
constexpr double kMinSparseProbability = 1e-9;
SparseOccupancyMap ToSparse(const VoxelGrid& grid, std::span<const std::int64_t> cells,
                            std::span<const double> p_occupied, double prior_occupied);

// The grid a GNSS agent (and the joint mapper) lays out around its fixes:
// map_height_m beyond them horizontally (a ray at 10 degrees rises 30 m over
// 170 m: most of a ray inside), from ground_m up to ground_m + map_height_m,
// on the lattice of multiples of cell_m. The fixes must not be empty.
VoxelGrid LatticeGridAroundFixes(std::span<const Eigen::Vector3d> fixes, double ground_m,
                                 double cell_m, double map_height_m);

// The observed voxels of a log-odds map on a lattice grid.
SparseOccupancyMap ToSparse(const LogOddsMap& map, const VoxelGrid& grid, double prior_occupied);

// The fusion of each agent's latest map: for every voxel some agent
// observed, prior + sum over agents of (log_odds - that agent's prior), the
// prior being the first map's (maps in agent id order). The result depends
// only on the set of maps, not on their order. All maps must share frame and
// resolution: an error names the first that does not.
Result<SparseOccupancyMap> FuseOccupancy(std::span<const SparseOccupancyMap> maps,
                                         const std::string& merger_id);

}  // namespace fleetmap::occupancy

#endif  // FLEETMAP_CORE_OCCUPANCY_SPARSE_OCCUPANCY_H_

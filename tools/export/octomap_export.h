#ifndef FLEETMAP_TOOLS_EXPORT_OCTOMAP_EXPORT_H_
#define FLEETMAP_TOOLS_EXPORT_OCTOMAP_EXPORT_H_

#include <cstdint>
#include <filesystem>
#include <span>

#include "core/common/result.h"
#include "core/occupancy/sparse_occupancy.h"
#include "core/occupancy/voxel_grid.h"

namespace fleetmap::exporting {

// Writes the observed cells of an occupancy map as an OctoMap OcTree of the
// grid's resolution (liboctomap), each cell's centre a leaf with the
// log-odds of its P(m = 1), so that the map opens in octovis and the ROS
// tools. ".bt" is OctoMap's binary format (occupied / free by the tree's
// threshold 0.5), ".ot" its full format (the probabilities kept, within
// [0.001, 0.999]: OctoMap's clamping thresholds are set so). Written
// atomically (temporary file + rename).
Status WriteOctomap(const occupancy::VoxelGrid& grid, std::span<const std::int64_t> cells,
                    std::span<const double> p_occupied, const std::filesystem::path& path);

// The same for a sparse map (an agent's or the merger's fused occupancy, in
// its ENU frame): every voxel a leaf of the map's resolution at its centre.
Status WriteOctomap(const occupancy::SparseOccupancyMap& map, const std::filesystem::path& path);

}  // namespace fleetmap::exporting

#endif  // FLEETMAP_TOOLS_EXPORT_OCTOMAP_EXPORT_H_

#ifndef FLEETMAP_TOOLS_RENDER_OCCUPANCY_RENDERER_H_
#define FLEETMAP_TOOLS_RENDER_OCCUPANCY_RENDERER_H_

#include <cstdint>
#include <filesystem>
#include <span>
#include <vector>

#include <Eigen/Core>

#include "core/common/result.h"
#include "core/occupancy/voxel_grid.h"

namespace fleetmap::render {

// Horizontal slices of a 3-D occupancy map, like paper 001's Figs. 6-7: one
// panel per height layer, side by side, each cell filled by P(m = 1) from
// white (free) to black (occupied), pale blue where no ray reached it;
// optional receiver tracks (ENU, drawn in red on every panel). Written
// atomically, SVG when path ends in .svg, else PNG.
Status RenderOccupancySlices(const occupancy::VoxelGrid& grid, std::span<const std::int64_t> cells,
                             std::span<const double> p_occupied,
                             std::span<const Eigen::Vector3d> track,
                             const std::filesystem::path& path, int max_panel_px = 480);

}  // namespace fleetmap::render

#endif  // FLEETMAP_TOOLS_RENDER_OCCUPANCY_RENDERER_H_

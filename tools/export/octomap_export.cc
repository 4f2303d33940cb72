#include "tools/export/octomap_export.h"

#include <fcntl.h>
#include <octomap/OcTree.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <system_error>

namespace fleetmap::exporting {

Status WriteOctomap(const occupancy::VoxelGrid& grid, std::span<const std::int64_t> cells,
                    std::span<const double> p_occupied, const std::filesystem::path& path) {
  if (cells.size() != p_occupied.size()) {
    return Error(path.string() + ": " + std::to_string(cells.size()) + " cells but " +
                 std::to_string(p_occupied.size()) + " probabilities");
  }
  const std::string extension = path.extension().string();
  if (extension != ".bt" && extension != ".ot") {
    return Error(path.string() + ": an OctoMap file ends in .bt or .ot");
  }
  octomap::OcTree tree(grid.cell_m());
  // OctoMap clamps values to its thresholds (0.12 and 0.97 by default):
  // widened so that the probabilities survive.
  constexpr double kClamp = 1e-3;
  tree.setClampingThresMin(kClamp);
  tree.setClampingThresMax(1.0 - kClamp);
  for (std::size_t i = 0; i < cells.size(); ++i) {
    const Eigen::Vector3d c = grid.Center(cells[i]);
    const double p = std::clamp(p_occupied[i], kClamp, 1.0 - kClamp);
    tree.setNodeValue(octomap::point3d(static_cast<float>(c.x()), static_cast<float>(c.y()),
                                       static_cast<float>(c.z())),
                      static_cast<float>(std::log(p / (1.0 - p))), /*lazy_eval=*/true);
  }
  tree.updateInnerOccupancy();
  const std::filesystem::path temporary =
      path.parent_path() / (path.filename().string() + ".tmp." + std::to_string(::getpid()));
  bool written = false;
  {
    // Debian's liboctomap is built with its debug messages on: every write
    // ends with " done." on stderr (fprintf). Kept off the user's terminal
    // while it writes: stderr points at /dev/null meanwhile (a message
    // another thread writes in that moment is lost with it).
    std::fflush(stderr);
    const int saved = ::dup(STDERR_FILENO);
    const int null = ::open("/dev/null", O_WRONLY | O_CLOEXEC);
    if (saved >= 0 && null >= 0) ::dup2(null, STDERR_FILENO);
    if (null >= 0) ::close(null);
    written =
        extension == ".bt" ? tree.writeBinary(temporary.string()) : tree.write(temporary.string());
    std::fflush(stderr);
    if (saved >= 0) {
      ::dup2(saved, STDERR_FILENO);
      ::close(saved);
    }
  }
  std::error_code ec;
  if (!written) {
    std::filesystem::remove(temporary, ec);
    return Error(path.string() + ": OctoMap could not write the file");
  }
  std::filesystem::rename(temporary, path, ec);
  if (ec) {
    std::filesystem::remove(temporary, ec);
    return Error(path.string() + ": cannot replace the file: " + ec.message());
  }
  return {};
}

Status WriteOctomap(const occupancy::SparseOccupancyMap& map, const std::filesystem::path& path) {
  if (Status s = map.Validate(); !s) return Error(path.string() + ": " + s.error());
  if (map.keys.empty()) return Error(path.string() + ": the occupancy map has no voxel");
  occupancy::VoxelKey lo = map.keys.front(), hi = map.keys.front();
  for (const occupancy::VoxelKey& k : map.keys) {
    lo = {std::min(lo.ix, k.ix), std::min(lo.iy, k.iy), std::min(lo.iz, k.iz)};
    hi = {std::max(hi.ix, k.ix), std::max(hi.iy, k.iy), std::max(hi.iz, k.iz)};
  }
  const double r = map.resolution_m;
  const occupancy::VoxelGrid grid(Eigen::Vector3d(lo.ix * r, lo.iy * r, lo.iz * r), r,
                                  hi.ix - lo.ix + 1, hi.iy - lo.iy + 1, hi.iz - lo.iz + 1);
  std::vector<std::int64_t> cells;
  std::vector<double> p;
  cells.reserve(map.keys.size());
  p.reserve(map.keys.size());
  for (std::size_t i = 0; i < map.keys.size(); ++i) {
    const occupancy::VoxelKey& k = map.keys[i];
    cells.push_back(grid.Index(k.ix - lo.ix, k.iy - lo.iy, k.iz - lo.iz));
    p.push_back(1.0 / (1.0 + std::exp(-static_cast<double>(map.log_odds[i]))));
  }
  return WriteOctomap(grid, cells, p, path);
}

}  // namespace fleetmap::exporting

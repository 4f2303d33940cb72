#include "tools/export/octomap_export.h"

#include <octomap/OcTree.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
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
  const bool written =
      extension == ".bt" ? tree.writeBinary(temporary.string()) : tree.write(temporary.string());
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

}  // namespace fleetmap::exporting

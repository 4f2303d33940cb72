#include "tools/export/octomap_export.h"

#include <octomap/OcTree.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <sstream>
#include <string>
#include <utility>

#include "core/io/atomic_file.h"
#include "core/occupancy/log_odds_map.h"

namespace fleetmap::exporting {

namespace {

// The leaves leaf(0 .. n - 1), each (centre, P(m = 1)), as an OcTree of
// `resolution` written atomically to path (.bt or .ot).
Status WriteTree(double resolution, std::size_t n,
                 const std::function<std::pair<Eigen::Vector3d, double>(std::size_t)>& leaf,
                 const std::filesystem::path& path) {
  const std::string extension = path.extension().string();
  if (extension != ".bt" && extension != ".ot") {
    return Error(path.string() + ": an OctoMap file ends in .bt or .ot");
  }
  octomap::OcTree tree(resolution);
  // OctoMap clamps values to its thresholds (0.12 and 0.97 by default):
  // widened so that the probabilities survive.
  constexpr double kClamp = 1e-3;
  tree.setClampingThresMin(kClamp);
  tree.setClampingThresMax(1.0 - kClamp);
  for (std::size_t i = 0; i < n; ++i) {
    const auto [c, p_occupied] = leaf(i);
    const double p = std::clamp(p_occupied, kClamp, 1.0 - kClamp);
    tree.setNodeValue(octomap::point3d(static_cast<float>(c.x()), static_cast<float>(c.y()),
                                       static_cast<float>(c.z())),
                      static_cast<float>(std::log(p / (1.0 - p))), /*lazy_eval=*/true);
  }
  tree.updateInnerOccupancy();
  // Written to memory, then atomically to the file.
  std::ostringstream out(std::ios::binary);
  if (extension == ".bt") {
    // What OcTree::writeBinary(ostream&) writes, step by step: its last
    // step (writeBinaryConst) prints " done." on stderr in Debian's build
    // of liboctomap (debug messages on), on the user's terminal. The
    // header is the .bt format's ("# Octomap OcTree binary file", the
    // library's binaryFileHeader; octovis and octomap_server read it).
    tree.toMaxLikelihood();  // as writeBinary does: binary leaves prune well
    tree.prune();
    out << "# Octomap OcTree binary file\n# (feel free to add / change comments, but leave the "
           "first line as it is!)\n#\n"
        << "id " << tree.getTreeType() << "\nsize " << tree.size() << "\nres "
        << tree.getResolution() << "\ndata\n";
    tree.writeBinaryData(out);
  } else {
    tree.write(out);  // prints nothing
  }
  if (!out.good()) return Error(path.string() + ": OctoMap could not write the tree");
  return WriteFileAtomically(path, out.view());
}

}  // namespace

Status WriteOctomap(const occupancy::VoxelGrid& grid, std::span<const std::int64_t> cells,
                    std::span<const double> p_occupied, const std::filesystem::path& path) {
  if (cells.size() != p_occupied.size()) {
    return Error(path.string() + ": " + std::to_string(cells.size()) + " cells but " +
                 std::to_string(p_occupied.size()) + " probabilities");
  }
  return WriteTree(
      grid.cell_m(), cells.size(),
      [&](std::size_t i) { return std::pair(grid.Center(cells[i]), p_occupied[i]); }, path);
}

Status WriteOctomap(const occupancy::SparseOccupancyMap& map, const std::filesystem::path& path) {
  if (Status s = map.Validate(); !s) return Error(path.string() + ": " + s.error());
  if (map.keys.empty()) return Error(path.string() + ": the occupancy map has no voxel");
  const double r = map.resolution_m;
  return WriteTree(
      r, map.keys.size(),
      [&](std::size_t i) {
        const occupancy::VoxelKey& k = map.keys[i];  // centre (i + 0.5) * resolution
        return std::pair(Eigen::Vector3d((k.ix + 0.5) * r, (k.iy + 0.5) * r, (k.iz + 0.5) * r),
                         occupancy::ProbabilityOfLogOdds(map.log_odds[i]));
      },
      path);
}

}  // namespace fleetmap::exporting

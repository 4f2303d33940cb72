#include "core/occupancy/sparse_occupancy.h"

#include <algorithm>
#include <cmath>
#include <map>

#include <fmt/format.h>

namespace fleetmap::occupancy {

Status SparseOccupancyMap::Validate() const {
  const std::string who = fmt::format("occupancy map of {} revision {}", agent_id, revision);
  if (!(std::isfinite(resolution_m) && resolution_m > 0.0)) {
    return Error(fmt::format("{}: resolution_m: {} must be > 0", who, resolution_m));
  }
  if (frame_id.empty()) return Error(who + ": frame_id: empty");
  if (!std::isfinite(prior_log_odds)) {
    return Error(fmt::format("{}: prior_log_odds: {} is not finite", who, prior_log_odds));
  }
  if (keys.size() != log_odds.size()) {
    return Error(fmt::format("{}: ix/iy/iz and log_odds: lengths {} and {} differ", who,
                             keys.size(), log_odds.size()));
  }
  for (std::size_t i = 0; i < keys.size(); ++i) {
    if (!std::isfinite(log_odds[i])) {
      return Error(fmt::format("{}: log_odds[{}]: {} is not finite", who, i, log_odds[i]));
    }
    if (i > 0 && !(keys[i - 1] < keys[i])) {
      return Error(
          fmt::format("{}: voxel [{}] ({}, {}, {}) is not after voxel [{}]: repeated or "
                      "out of order",
                      who, i, keys[i].ix, keys[i].iy, keys[i].iz, i - 1));
    }
  }
  return {};
}

std::string EnuFrameId(double latitude_deg, double longitude_deg, double height_m) {
  return fmt::format("enu:{:.7f},{:.7f},{:.3f}", latitude_deg, longitude_deg, height_m);
}

VoxelKey LatticeOffset(const VoxelGrid& grid) {
  const Eigen::Vector3d o = grid.origin() / grid.cell_m();
  const Eigen::Vector3d r = o.array().round();
  FLEETMAP_CHECK((o - r).cwiseAbs().maxCoeff() < 1e-6, "the grid is not on its lattice");
  return {static_cast<std::int32_t>(r.x()), static_cast<std::int32_t>(r.y()),
          static_cast<std::int32_t>(r.z())};
}

VoxelGrid LatticeGrid(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, double cell_m) {
  const Eigen::Vector3d first = (lo / cell_m).array().floor();
  const Eigen::Vector3d last = (hi / cell_m).array().ceil();
  const Eigen::Vector3d n = (last - first).cwiseMax(Eigen::Vector3d::Ones());
  return VoxelGrid(first * cell_m, cell_m, static_cast<int>(n.x()), static_cast<int>(n.y()),
                   static_cast<int>(n.z()));
}

VoxelGrid LatticeGridAroundFixes(std::span<const Eigen::Vector3d> fixes, double ground_m,
                                 double cell_m, double map_height_m) {
  FLEETMAP_CHECK(!fixes.empty(), "LatticeGridAroundFixes: no fix");
  Eigen::Vector3d lo = fixes.front(), hi = fixes.front();
  for (const Eigen::Vector3d& f : fixes) {
    lo = lo.cwiseMin(f);
    hi = hi.cwiseMax(f);
  }
  const double margin = map_height_m;
  return LatticeGrid(Eigen::Vector3d(lo.x() - margin, lo.y() - margin, ground_m),
                     Eigen::Vector3d(hi.x() + margin, hi.y() + margin, ground_m + map_height_m),
                     cell_m);
}

SparseOccupancyMap ToSparse(const VoxelGrid& grid, std::span<const std::int64_t> cells,
                            std::span<const double> p_occupied, double prior_occupied) {
  FLEETMAP_CHECK(cells.size() == p_occupied.size(), "ToSparse: one probability per cell");
  SparseOccupancyMap out;
  out.resolution_m = grid.cell_m();
  out.prior_log_odds = static_cast<float>(std::log(prior_occupied / (1.0 - prior_occupied)));
  const VoxelKey offset = LatticeOffset(grid);
  std::vector<std::pair<VoxelKey, float>> voxels;
  for (std::size_t i = 0; i < cells.size(); ++i) {
    const Eigen::Vector3i c = grid.Coordinates(cells[i]);
    // Finite log-odds: beliefs of 1 - 1e-17 round to 1.
    const double p = std::clamp(p_occupied[i], kMinSparseProbability, 1.0 - kMinSparseProbability);
    voxels.push_back({{offset.ix + c.x(), offset.iy + c.y(), offset.iz + c.z()},
                      static_cast<float>(std::log(p / (1.0 - p)))});
  }
  std::sort(voxels.begin(), voxels.end(),
            [](const auto& a, const auto& b) { return a.first < b.first; });
  for (const auto& [key, l] : voxels) {
    out.keys.push_back(key);
    out.log_odds.push_back(l);
  }
  return out;
}

SparseOccupancyMap ToSparse(const LogOddsMap& map, const VoxelGrid& grid, double prior_occupied) {
  const std::vector<std::int64_t> cells = map.ObservedCells();
  std::vector<double> p;
  p.reserve(cells.size());
  for (const std::int64_t cell : cells) p.push_back(map.Probability(cell));
  return ToSparse(grid, cells, p, prior_occupied);
}

Result<SparseOccupancyMap> FuseOccupancy(std::span<const SparseOccupancyMap> maps,
                                         const std::string& merger_id) {
  SparseOccupancyMap fused;
  fused.agent_id = merger_id;
  if (maps.empty()) return fused;
  std::vector<const SparseOccupancyMap*> ordered;
  for (const SparseOccupancyMap& m : maps) ordered.push_back(&m);
  std::sort(ordered.begin(), ordered.end(),
            [](const auto* a, const auto* b) { return a->agent_id < b->agent_id; });
  const SparseOccupancyMap& first = *ordered.front();
  fused.frame_id = first.frame_id;
  fused.resolution_m = first.resolution_m;
  fused.prior_log_odds = first.prior_log_odds;
  // Evidence summed in double, agents in id order: the same maps give the
  // same floats whatever order they came in.
  std::map<VoxelKey, double> evidence;
  for (const SparseOccupancyMap* m : ordered) {
    if (m->frame_id != first.frame_id || m->resolution_m != first.resolution_m) {
      return Error(fmt::format(
          "occupancy map of {}: frame {} at {} m does not fuse with {}'s frame {} at {} m",
          m->agent_id, m->frame_id, m->resolution_m, first.agent_id, first.frame_id,
          first.resolution_m));
    }
    for (std::size_t i = 0; i < m->keys.size(); ++i) {
      evidence[m->keys[i]] += static_cast<double>(m->log_odds[i]) - m->prior_log_odds;
    }
  }
  for (const auto& [key, e] : evidence) {
    fused.keys.push_back(key);
    fused.log_odds.push_back(static_cast<float>(fused.prior_log_odds + e));
  }
  return fused;
}

}  // namespace fleetmap::occupancy

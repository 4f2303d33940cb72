#include "core/occupancy/voxel_grid.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "core/common/result.h"

namespace fleetmap::occupancy {

VoxelGrid::VoxelGrid(const Eigen::Vector3d& origin, double cell_m, int nx, int ny, int nz)
    : origin_(origin), cell_m_(cell_m), nx_(nx), ny_(ny), nz_(nz) {
  FLEETMAP_CHECK(std::isfinite(cell_m) && cell_m > 0.0, "VoxelGrid: cell size must be > 0");
  FLEETMAP_CHECK(nx > 0 && ny > 0 && nz > 0, "VoxelGrid: every dimension must be >= 1");
  FLEETMAP_CHECK(origin.allFinite(), "VoxelGrid: origin must be finite");
}

Eigen::Vector3i VoxelGrid::CellOf(const Eigen::Vector3d& p) const {
  const Eigen::Vector3d u = (p - origin_) / cell_m_;
  return {static_cast<int>(std::floor(u.x())), static_cast<int>(std::floor(u.y())),
          static_cast<int>(std::floor(u.z()))};
}

Eigen::Vector3i VoxelGrid::Coordinates(std::int64_t index) const {
  const auto x = static_cast<int>(index % nx_);
  const auto y = static_cast<int>((index / nx_) % ny_);
  const auto z = static_cast<int>(index / (static_cast<std::int64_t>(nx_) * ny_));
  return {x, y, z};
}

Eigen::Vector3d VoxelGrid::Center(std::int64_t index) const {
  return origin_ + (Coordinates(index).cast<double>().array() + 0.5).matrix() * cell_m_;
}

std::size_t VoxelGrid::TraceRay(const Eigen::Vector3d& from, const Eigen::Vector3d& direction,
                                std::vector<std::int64_t>& cells) const {
  FLEETMAP_CHECK(direction.allFinite() && direction.squaredNorm() > 0.0,
                 "TraceRay: direction must be finite and non-zero");
  const Eigen::Vector3d d = direction.normalized();
  const Eigen::Vector3d size(nx_ * cell_m_, ny_ * cell_m_, nz_ * cell_m_);
  // Clip the ray against the box (slab method): t in [t_enter, t_exit].
  double t_enter = 0.0, t_exit = std::numeric_limits<double>::infinity();
  for (int a = 0; a < 3; ++a) {
    const double lo = origin_[a], hi = origin_[a] + size[a];
    if (d[a] == 0.0) {
      if (from[a] < lo || from[a] >= hi) return 0;
      continue;
    }
    double t0 = (lo - from[a]) / d[a], t1 = (hi - from[a]) / d[a];
    if (t0 > t1) std::swap(t0, t1);
    t_enter = std::max(t_enter, t0);
    t_exit = std::min(t_exit, t1);
  }
  if (t_enter >= t_exit) return 0;
  const Eigen::Vector3d start = from + t_enter * d;
  Eigen::Vector3i c = CellOf(start);
  // On the far faces rounding can put the entry one cell outside.
  for (int a = 0; a < 3; ++a) {
    const int n = a == 0 ? nx_ : a == 1 ? ny_ : nz_;
    c[a] = std::clamp(c[a], 0, n - 1);
  }
  // Amanatides-Woo: per axis the step, the t of the next boundary and the t
  // between boundaries.
  int step[3];
  double t_max[3], t_delta[3];
  for (int a = 0; a < 3; ++a) {
    if (d[a] > 0.0) {
      step[a] = 1;
      t_max[a] = t_enter + ((origin_[a] + (c[a] + 1) * cell_m_) - start[a]) / d[a];
      t_delta[a] = cell_m_ / d[a];
    } else if (d[a] < 0.0) {
      step[a] = -1;
      t_max[a] = t_enter + ((origin_[a] + c[a] * cell_m_) - start[a]) / d[a];
      t_delta[a] = -cell_m_ / d[a];
    } else {
      step[a] = 0;
      t_max[a] = std::numeric_limits<double>::infinity();
      t_delta[a] = std::numeric_limits<double>::infinity();
    }
  }
  // The linear index moves by a stride per step; only the axis stepped can
  // leave the box. Scalars per axis (not arrays indexed by the axis) keep the
  // loop in registers: the tracer is the mapper's inner loop.
  const std::int64_t sx = step[0], sy = static_cast<std::int64_t>(step[1]) * nx_,
                     sz = static_cast<std::int64_t>(step[2]) * nx_ * ny_;
  const int lx = step[0] > 0 ? nx_ : -1, ly = step[1] > 0 ? ny_ : -1, lz = step[2] > 0 ? nz_ : -1;
  double tx = t_max[0], ty = t_max[1], tz = t_max[2];
  int cx = c.x(), cy = c.y(), cz = c.z();
  std::int64_t index = Index(cx, cy, cz);
  const std::size_t before = cells.size();
  for (;;) {
    cells.push_back(index);
    if (tx < ty && tx < tz) {
      if (tx >= t_exit || (cx += step[0]) == lx) break;
      index += sx;
      tx += t_delta[0];
    } else if (ty < tz) {
      if (ty >= t_exit || (cy += step[1]) == ly) break;
      index += sy;
      ty += t_delta[1];
    } else {
      if (tz >= t_exit || (cz += step[2]) == lz) break;
      index += sz;
      tz += t_delta[2];
    }
  }
  return cells.size() - before;
}

std::vector<std::pair<std::int64_t, std::int64_t>> FaceNeighbourPairs(const VoxelGrid& grid) {
  std::vector<std::pair<std::int64_t, std::int64_t>> pairs;
  for (int iz = 0; iz < grid.nz(); ++iz) {
    for (int iy = 0; iy < grid.ny(); ++iy) {
      for (int ix = 0; ix < grid.nx(); ++ix) {
        const std::int64_t c = grid.Index(ix, iy, iz);
        if (ix + 1 < grid.nx()) pairs.emplace_back(c, grid.Index(ix + 1, iy, iz));
        if (iy + 1 < grid.ny()) pairs.emplace_back(c, grid.Index(ix, iy + 1, iz));
        if (iz + 1 < grid.nz()) pairs.emplace_back(c, grid.Index(ix, iy, iz + 1));
      }
    }
  }
  return pairs;
}

Eigen::Vector3d SatelliteDirection(double elevation_deg, double azimuth_deg) {
  const double el = elevation_deg * std::numbers::pi / 180.0;
  const double az = azimuth_deg * std::numbers::pi / 180.0;
  // Azimuth clockwise from north: east = sin, north = cos.
  return {std::cos(el) * std::sin(az), std::cos(el) * std::cos(az), std::sin(el)};
}

}  // namespace fleetmap::occupancy

#ifndef FLEETMAP_CORE_OCCUPANCY_VOXEL_GRID_H_
#define FLEETMAP_CORE_OCCUPANCY_VOXEL_GRID_H_

#include <cstdint>
#include <utility>
#include <vector>

#include <Eigen/Core>

// The 3-D grid of the GNSS SNR occupancy map (paper 001, II.A: the map is a
// 3-D grid of cells m_i in {0, 1}) over an axis-aligned box of a local ENU
// frame: x east, y north, z up, metres.
namespace fleetmap::occupancy {

class VoxelGrid {
 public:
  // origin: the box's minimum corner; nx * ny * nz cubic cells of cell_m.
  VoxelGrid(const Eigen::Vector3d& origin, double cell_m, int nx, int ny, int nz);

  const Eigen::Vector3d& origin() const { return origin_; }
  double cell_m() const { return cell_m_; }
  int nx() const { return nx_; }
  int ny() const { return ny_; }
  int nz() const { return nz_; }
  std::int64_t num_cells() const { return static_cast<std::int64_t>(nx_) * ny_ * nz_; }

  // x fastest, then y, then z.
  std::int64_t Index(int ix, int iy, int iz) const {
    return (static_cast<std::int64_t>(iz) * ny_ + iy) * nx_ + ix;
  }
  Eigen::Vector3i CellOf(const Eigen::Vector3d& p) const;  // may lie outside
  bool Contains(const Eigen::Vector3i& c) const {
    return c.x() >= 0 && c.y() >= 0 && c.z() >= 0 && c.x() < nx_ && c.y() < ny_ && c.z() < nz_;
  }
  Eigen::Vector3i Coordinates(std::int64_t index) const;
  Eigen::Vector3d Center(std::int64_t index) const;

  // Appends to cells the indices of the cells the ray from `from` along
  // `direction` (any length > 0) passes through, in order, until it leaves
  // the box: the 3-D DDA of Amanatides and Woo (1987). A start outside the
  // box is first moved along the ray to where it enters. Returns the number
  // of cells appended.
  std::size_t TraceRay(const Eigen::Vector3d& from, const Eigen::Vector3d& direction,
                       std::vector<std::int64_t>& cells) const;

 private:
  Eigen::Vector3d origin_;
  double cell_m_;
  int nx_, ny_, nz_;
};

// Every pair of face neighbours of the grid (cells that share a face), each
// once as (lower index, higher index): 3 n - (nx ny + ny nz + nz nx) pairs.
std::vector<std::pair<std::int64_t, std::int64_t>> FaceNeighbourPairs(const VoxelGrid& grid);

// Unit vector from the receiver towards a satellite in the local ENU frame.
Eigen::Vector3d SatelliteDirection(double elevation_deg, double azimuth_deg);

}  // namespace fleetmap::occupancy

#endif  // FLEETMAP_CORE_OCCUPANCY_VOXEL_GRID_H_

#ifndef FLEETMAP_CORE_COMMON_POINT_GRID_H_
#define FLEETMAP_CORE_COMMON_POINT_GRID_H_

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <span>
#include <utility>
#include <vector>

#include <Eigen/Core>
#include <absl/container/flat_hash_map.h>

namespace fleetmap {

// Points in a uniform grid of square cells (a hash of the occupied cells),
// for neighbourhood queries in time proportional to the points in the cells
// a disc touches. With cells at least as large as the radius asked, a query
// reads 2 x 2 or 3 x 3 cells. Holds a view of the points: they must outlive
// the grid and stay unchanged.
class PointGrid {
 public:
  PointGrid(std::span<const Eigen::Vector2d> points, double cell_m)
      : points_(points), cell_m_(cell_m) {
    for (std::size_t i = 0; i < points.size(); ++i) cells_[Key(points[i])].push_back(i);
  }

  // Calls visit(i) for every point i in the cells that the square of half
  // side radius about p touches (every point within radius of p, and maybe
  // some farther, which visit tests), in no promised order, until visit
  // returns true; returns whether it did.
  template <typename Visit>
  bool ForEachNear(const Eigen::Vector2d& p, double radius, Visit&& visit) const {
    const auto [x0, y0] = Key(p - Eigen::Vector2d(radius, radius));
    const auto [x1, y1] = Key(p + Eigen::Vector2d(radius, radius));
    for (std::int64_t x = x0; x <= x1; ++x) {
      for (std::int64_t y = y0; y <= y1; ++y) {
        const auto cell = cells_.find(std::pair(x, y));
        if (cell == cells_.end()) continue;
        for (const std::size_t i : cell->second) {
          if (visit(i)) return true;
        }
      }
    }
    return false;
  }

  // Whether pred(i) holds for some point i strictly closer than radius to p.
  template <typename Pred>
  bool AnyWithin(const Eigen::Vector2d& p, double radius, Pred&& pred) const {
    if (radius <= 0.0) return false;
    return ForEachNear(p, radius,
                       [&](std::size_t i) { return (points_[i] - p).norm() < radius && pred(i); });
  }

 private:
  std::pair<std::int64_t, std::int64_t> Key(const Eigen::Vector2d& p) const {
    return {static_cast<std::int64_t>(std::floor(p.x() / cell_m_)),
            static_cast<std::int64_t>(std::floor(p.y() / cell_m_))};
  }
  std::span<const Eigen::Vector2d> points_;
  double cell_m_;
  absl::flat_hash_map<std::pair<std::int64_t, std::int64_t>, std::vector<std::size_t>> cells_;
};

}  // namespace fleetmap

#endif  // FLEETMAP_CORE_COMMON_POINT_GRID_H_

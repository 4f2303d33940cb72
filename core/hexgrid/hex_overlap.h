#ifndef FLEETMAP_CORE_HEXGRID_HEX_OVERLAP_H_
#define FLEETMAP_CORE_HEXGRID_HEX_OVERLAP_H_

#include <array>
#include <span>

#include <Eigen/Core>
#include <absl/container/inlined_vector.h>

#include "core/hexgrid/cell_mover.h"
#include "core/hexgrid/hex_grid.h"
#include "core/transform/rigid2d.h"

namespace fleetmap {

// Area of the intersection of two convex polygons, vertices counter-clockwise
// (Sutherland-Hodgman clipping of a by b, then the shoelace formula). 0 when
// they do not overlap or touch only along an edge.
double ConvexIntersectionArea(std::span<const Eigen::Vector2d> a,
                              std::span<const Eigen::Vector2d> b);

// The share of a moved hexagon's area that falls in one hexagon of the grid.
struct AreaShare {
  HexCell cell;
  double fraction = 0.0;  // (0, 1]
};
using AreaShares = absl::InlinedVector<AreaShare, 7>;

// Where the hexagons of the grid fall after a rigid move, by area (ours, not
// the thesis': 3.3.2 moves only the centre, CellMover; docs/method.md, "The
// area-weighted move"). A moved hexagon overlaps at most the hexagon its
// centre lands in and that hexagon's six neighbours: any point of it is
// within one side of its centre, so a hexagon it overlaps has its centre
// within two sides of the moved centre and within three of the landing
// hexagon's, which excludes the second ring (centres at 3 and 2 sqrt(3)
// sides) but for sets of no area.
class AreaSharer {
 public:
  // Shares below this are dropped (slivers from rounding at vertices).
  static constexpr double kMinFraction = 1e-9;

  AreaSharer(const HexGrid& grid, const Rigid2d& target_from_source);

  // The hexagons the source hexagon `cell` overlaps after the move, the one
  // its centre lands in first (as CellMover lands it), then its neighbours
  // counter-clockwise from (q + 1, r); fractions of the hexagon's area,
  // normalized to sum to 1.
  AreaShares Shares(HexCell cell) const;

 private:
  const HexGrid& grid_;
  Rigid2d target_from_source_;
  CellMover mover_;
  std::array<Eigen::Vector2d, 6> moved_corners_;  // a moved hexagon's vertices about its centre
  std::array<Eigen::Vector2d, 6> corners_;        // a grid hexagon's vertices about its centre
};

}  // namespace fleetmap

#endif  // FLEETMAP_CORE_HEXGRID_HEX_OVERLAP_H_

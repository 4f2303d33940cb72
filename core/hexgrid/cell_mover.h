#ifndef FLEETMAP_CORE_HEXGRID_CELL_MOVER_H_
#define FLEETMAP_CORE_HEXGRID_CELL_MOVER_H_

#include <Eigen/Core>

#include "core/hexgrid/hex_grid.h"
#include "core/transform/rigid2d.h"

namespace fleetmap {

// The transformation on the fixed grid (thesis 3.3.2): a point (a hexagon
// centre) of the source frame is rotated and translated by
// target_from_source and gets the cell of the same grid it falls in.
//
// Decision (docs/method.md): the moved point's fractional axial coordinates
// are one affine map of the source point, the rigid transform and the
// grid's axial basis folded together (4 multiplications and 4 additions
// instead of the transform followed by HexGrid::PointToCell's 4 and 2 and a
// division). The two agree up to the last bits of the coordinates, which
// matters only for a centre within ~1e-15 sides of a hexagon edge; every
// implementation of the transformation (TransformVisibilityMap, the check
// stage's VisibilityMismatchEvaluator, the thesis baseline of the benchmark)
// uses this class, so they agree bit for bit.
class CellMover {
 public:
  CellMover(const HexGrid& grid, const Rigid2d& target_from_source) {
    const Eigen::Matrix2d& rot = target_from_source.rotation();
    const Eigen::Vector2d& t = target_from_source.translation();
    const double inv = grid.inv_side_m();
    constexpr double kSqrt3Over3 = HexGrid::kSqrt3Over3;
    // qf = inv (sqrt(3)/3 x' - y'/3), rf = inv (2/3 y'), (x', y') = R p + t.
    q_x_ = inv * (kSqrt3Over3 * rot(0, 0) - rot(1, 0) / 3.0);
    q_y_ = inv * (kSqrt3Over3 * rot(0, 1) - rot(1, 1) / 3.0);
    q_0_ = inv * (kSqrt3Over3 * t.x() - t.y() / 3.0);
    r_x_ = inv * (2.0 / 3.0 * rot(1, 0));
    r_y_ = inv * (2.0 / 3.0 * rot(1, 1));
    r_0_ = inv * (2.0 / 3.0 * t.y());
  }

  // Fractional axial coordinates of the moved point (x, y).
  double Qf(double x, double y) const { return q_x_ * x + q_y_ * y + q_0_; }
  double Rf(double x, double y) const { return r_x_ * x + r_y_ * y + r_0_; }
  HexCell Land(double x, double y) const { return HexGrid::RoundAxial(Qf(x, y), Rf(x, y)); }
  HexCell Land(const Eigen::Vector2d& point) const { return Land(point.x(), point.y()); }

 private:
  double q_x_, q_y_, q_0_;
  double r_x_, r_y_, r_0_;
};

}  // namespace fleetmap

#endif  // FLEETMAP_CORE_HEXGRID_CELL_MOVER_H_

#include "core/hexgrid/hex_overlap.h"

#include <algorithm>

namespace fleetmap {
namespace {

// Twice the signed area of the triangle (o, a, b): > 0 when b is left of o->a.
double Cross(const Eigen::Vector2d& o, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  return (a.x() - o.x()) * (b.y() - o.y()) - (a.y() - o.y()) * (b.x() - o.x());
}

}  // namespace

double ConvexIntersectionArea(std::span<const Eigen::Vector2d> a,
                              std::span<const Eigen::Vector2d> b) {
  // Two hexagons clip to at most 12 vertices; more room for general input.
  absl::InlinedVector<Eigen::Vector2d, 16> poly(a.begin(), a.end());
  absl::InlinedVector<Eigen::Vector2d, 16> next;
  for (std::size_t e = 0; e < b.size() && !poly.empty(); ++e) {
    const Eigen::Vector2d& p = b[e];
    const Eigen::Vector2d& q = b[(e + 1) % b.size()];
    next.clear();
    for (std::size_t i = 0; i < poly.size(); ++i) {
      const Eigen::Vector2d& s = poly[i];
      const Eigen::Vector2d& t = poly[(i + 1) % poly.size()];
      const double ds = Cross(p, q, s);
      const double dt = Cross(p, q, t);
      if (ds >= 0.0) next.push_back(s);
      if ((ds >= 0.0) != (dt >= 0.0)) next.push_back(s + (t - s) * (ds / (ds - dt)));
    }
    poly.swap(next);
  }
  double twice = 0.0;
  for (std::size_t i = 0; i < poly.size(); ++i) {
    const Eigen::Vector2d& s = poly[i];
    const Eigen::Vector2d& t = poly[(i + 1) % poly.size()];
    twice += s.x() * t.y() - s.y() * t.x();
  }
  return std::max(0.0, 0.5 * twice);
}

AreaSharer::AreaSharer(const HexGrid& grid, const Rigid2d& target_from_source)
    : grid_(grid), target_from_source_(target_from_source), mover_(grid, target_from_source) {
  const std::array<Eigen::Vector2d, 6> origin = grid.CellPolygon(HexCell{0, 0});
  for (int i = 0; i < 6; ++i) {
    corners_[i] = origin[i];
    moved_corners_[i] = target_from_source.rotation() * origin[i];
  }
}

AreaShares AreaSharer::Shares(HexCell cell) const {
  const Eigen::Vector2d center = target_from_source_ * grid_.CellCenter(cell);
  std::array<Eigen::Vector2d, 6> moved;
  for (int i = 0; i < 6; ++i) moved[i] = center + moved_corners_[i];
  const HexCell landed = mover_.Land(grid_.CellCenter(cell));
  std::array<HexCell, 7> around;
  around[0] = landed;
  const std::array<HexCell, 6> neighbors = HexGrid::Neighbors(landed);
  for (int i = 0; i < 6; ++i) around[i + 1] = neighbors[i];

  AreaShares shares;
  double total = 0.0;
  for (const HexCell target : around) {
    const Eigen::Vector2d target_center = grid_.CellCenter(target);
    std::array<Eigen::Vector2d, 6> polygon;
    for (int i = 0; i < 6; ++i) polygon[i] = target_center + corners_[i];
    const double area = ConvexIntersectionArea(moved, polygon);
    if (area > 0.0) {
      shares.push_back({target, area});
      total += area;
    }
  }
  AreaShares out;
  for (const AreaShare& s : shares) {
    const double fraction = s.fraction / total;
    if (fraction >= kMinFraction) out.push_back({s.cell, fraction});
  }
  // Renormalized after the drop, so that the fractions still sum to 1.
  double kept = 0.0;
  for (const AreaShare& s : out) kept += s.fraction;
  for (AreaShare& s : out) s.fraction /= kept;
  return out;
}

}  // namespace fleetmap

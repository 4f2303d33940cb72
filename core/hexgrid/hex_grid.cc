#include "core/hexgrid/hex_grid.h"

#include <cmath>
#include <cstdlib>
#include <numbers>

#include "core/common/result.h"

namespace fleetmap {
namespace {

constexpr double kSqrt3 = std::numbers::sqrt3;

}  // namespace

HexGrid::HexGrid(double side_m) : side_m_(side_m), inv_side_m_(1.0 / side_m) {
  FLEETMAP_CHECK(std::isfinite(side_m) && side_m > 0.0, "hex side must be finite and > 0");
}

Eigen::Vector2d HexGrid::CellCenter(HexCell cell) const {
  return {side_m_ * kSqrt3 * (cell.q + 0.5 * cell.r), side_m_ * 1.5 * cell.r};
}

std::array<HexCell, 6> HexGrid::Neighbors(HexCell c) {
  return {HexCell{c.q + 1, c.r}, HexCell{c.q, c.r + 1}, HexCell{c.q - 1, c.r + 1},
          HexCell{c.q - 1, c.r}, HexCell{c.q, c.r - 1}, HexCell{c.q + 1, c.r - 1}};
}

std::array<Eigen::Vector2d, 6> HexGrid::CellPolygon(HexCell cell) const {
  const Eigen::Vector2d center = CellCenter(cell);
  std::array<Eigen::Vector2d, 6> vertices;
  for (int i = 0; i < 6; ++i) {
    const double angle = std::numbers::pi / 180.0 * (60.0 * i + 30.0);
    vertices[i] = center + side_m_ * Eigen::Vector2d(std::cos(angle), std::sin(angle));
  }
  return vertices;
}

int HexGrid::Distance(HexCell a, HexCell b) {
  const int dq = a.q - b.q;
  const int dr = a.r - b.r;
  return (std::abs(dq) + std::abs(dr) + std::abs(dq + dr)) / 2;
}

double HexGrid::CellArea() const { return 1.5 * kSqrt3 * side_m_ * side_m_; }

}  // namespace fleetmap

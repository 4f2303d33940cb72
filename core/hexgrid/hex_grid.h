#ifndef FLEETMAP_CORE_HEXGRID_HEX_GRID_H_
#define FLEETMAP_CORE_HEXGRID_HEX_GRID_H_

#include <array>
#include <bit>
#include <cmath>
#include <cstdint>

#include <Eigen/Core>

namespace fleetmap {

// A hexagon of the grid in axial coordinates (q, r); the third cube
// coordinate is s = -q - r. See docs/map-format.md for the layout.
struct HexCell {
  std::int32_t q = 0;
  std::int32_t r = 0;

  friend bool operator==(const HexCell&, const HexCell&) = default;
  friend auto operator<=>(const HexCell&, const HexCell&) = default;
};

// 64-bit key of a cell for hashing: q in the high, r in the low 32 bits.
inline std::uint64_t CellKey(HexCell c) {
  return (static_cast<std::uint64_t>(static_cast<std::uint32_t>(c.q)) << 32) |
         static_cast<std::uint32_t>(c.r);
}
inline HexCell CellFromKey(std::uint64_t key) {
  return {static_cast<std::int32_t>(static_cast<std::uint32_t>(key >> 32)),
          static_cast<std::int32_t>(static_cast<std::uint32_t>(key & 0xffffffffu))};
}

// Regular hexagons of side length side_m() metres in the fixed "pointy-top"
// orientation (a vertex points along +y), cell (0, 0) centred at the origin
// (thesis 3.1: one fixed grid for every map, 3.3.2).
//
// Point -> cell is exact cube rounding of the fractional axial coordinates:
// every point gets the cell whose centre is nearest. Points on an edge or a
// vertex (equidistant within rounding) go to one of the cells that share it,
// chosen by rounding half up on the cube coordinates, a rule that is
// invariant under translation by whole cells.
class HexGrid {
 public:
  static constexpr double kSqrt3Over3 = 0.57735026918962576451;  // of the axial basis

  explicit HexGrid(double side_m);

  double side_m() const { return side_m_; }
  double inv_side_m() const { return inv_side_m_; }

  HexCell PointToCell(const Eigen::Vector2d& point) const {
    return PointToCell(point.x(), point.y());
  }
  HexCell PointToCell(double x, double y) const {
    // Fractional axial coordinates of the pointy-top layout.
    return RoundAxial((kSqrt3Over3 * x - y / 3.0) * inv_side_m_, (2.0 / 3.0 * y) * inv_side_m_);
  }
  // The cell of fractional axial coordinates (qf, rf): cube rounding, half
  // up (translation invariant), then q + r + s = 0 restored by recomputing
  // the coordinate that rounding moved most. Without branches (bitwise & and
  // selects): the check stage runs this for every hexagon of every candidate,
  // which coordinate to fix is unpredictable, and loops over many points
  // vectorize. Coordinates beyond +-2^29 (and NaN) are clamped to it first:
  // such points (over 5 * 10^8 side lengths out) get a cell on that bound, a
  // meaningless but well-defined answer.
  static HexCell RoundAxial(double qf, double rf) {
    // A bitwise select (a conditional on doubles stops GCC's if-conversion).
    const std::uint64_t keep =
        0 - static_cast<std::uint64_t>((std::abs(qf) < kAxialLimit) & (std::abs(rf) < kAxialLimit));
    const auto limit = std::bit_cast<std::uint64_t>(kAxialLimit);
    qf = std::bit_cast<double>((std::bit_cast<std::uint64_t>(qf) & keep) | (limit & ~keep));
    rf = std::bit_cast<double>((std::bit_cast<std::uint64_t>(rf) & keep) | (limit & ~keep));
    const double sf = -qf - rf;
    const double rq = Floor(qf + 0.5);
    const double rr = Floor(rf + 0.5);
    const double rs = Floor(sf + 0.5);
    const double dq = std::abs(rq - qf);
    const double dr = std::abs(rr - rf);
    const double ds = std::abs(rs - sf);
    const bool fix_q = (dq > dr) & (dq > ds);
    const bool fix_r = !fix_q & (dr > ds);
    const auto iq = static_cast<std::int32_t>(rq);
    const auto ir = static_cast<std::int32_t>(rr);
    const auto is = static_cast<std::int32_t>(rs);
    const std::int32_t q = fix_q ? -ir - is : iq;
    const std::int32_t r = fix_r ? -iq - is : ir;
    return {q, r};
  }
  Eigen::Vector2d CellCenter(HexCell cell) const;
  // The six neighbours, counter-clockwise starting with (q + 1, r).
  static std::array<HexCell, 6> Neighbors(HexCell cell);
  // The six vertices, counter-clockwise starting with the one at 30 degrees.
  std::array<Eigen::Vector2d, 6> CellPolygon(HexCell cell) const;
  // Number of cells between a and b (hex distance).
  static int Distance(HexCell a, HexCell b);
  // Area of one hexagon, m^2.
  double CellArea() const;

 private:
  static constexpr double kAxialLimit = 536870912.0;  // 2^29
  // std::floor for |v| <= 2^31 - 1 (RoundAxial's clamping keeps |qf|, |rf|
  // and |sf| = |qf + rf| at most 2^30), without a libm call on baseline x86-64 and
  // through a 32-bit conversion so that loops over many points vectorize
  // (SSE2/AVX2 have no packed double -> int64 conversion).
  static double Floor(double v) {
    const double t = static_cast<double>(static_cast<std::int32_t>(v));
    return t - static_cast<double>(t > v);
  }

  double side_m_;
  double inv_side_m_;
};

}  // namespace fleetmap

#endif  // FLEETMAP_CORE_HEXGRID_HEX_GRID_H_

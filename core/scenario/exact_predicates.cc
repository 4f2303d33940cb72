#include "core/scenario/exact_predicates.h"

#include <vector>

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_2_algorithms.h>

namespace fleetmap {
namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point = Kernel::Point_2;

Point ToCgal(const Eigen::Vector2d& p) { return Point(p.x(), p.y()); }

std::vector<Point> ToCgal(std::span<const Eigen::Vector2d> polygon) {
  std::vector<Point> points;
  points.reserve(polygon.size());
  for (const Eigen::Vector2d& p : polygon) points.push_back(ToCgal(p));
  return points;
}

}  // namespace

bool SegmentsIntersect(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c,
                       const Eigen::Vector2d& d) {
  return CGAL::do_intersect(Kernel::Segment_2(ToCgal(a), ToCgal(b)),
                            Kernel::Segment_2(ToCgal(c), ToCgal(d)));
}

bool IsSimplePolygon(std::span<const Eigen::Vector2d> polygon) {
  if (polygon.size() < 3) return false;
  const std::vector<Point> points = ToCgal(polygon);
  return CGAL::is_simple_2(points.begin(), points.end(), Kernel());
}

Side PolygonSide(std::span<const Eigen::Vector2d> polygon, const Eigen::Vector2d& point) {
  const std::vector<Point> points = ToCgal(polygon);
  switch (CGAL::bounded_side_2(points.begin(), points.end(), ToCgal(point), Kernel())) {
    case CGAL::ON_BOUNDED_SIDE:
      return Side::kInside;
    case CGAL::ON_BOUNDARY:
      return Side::kBoundary;
    case CGAL::ON_UNBOUNDED_SIDE:
      break;
  }
  return Side::kOutside;
}

}  // namespace fleetmap

#ifndef FLEETMAP_CORE_SCENARIO_EXACT_PREDICATES_H_
#define FLEETMAP_CORE_SCENARIO_EXACT_PREDICATES_H_

#include <span>

#include <Eigen/Core>

namespace fleetmap {

// Exact geometric predicates on double coordinates, from CGAL's
// Exact_predicates_inexact_constructions_kernel. CGAL stays behind this
// header: nothing else in fleetmap includes it.

// Whether the closed segments a-b and c-d share a point.
bool SegmentsIntersect(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c,
                       const Eigen::Vector2d& d);

// Whether the polygon (vertices in order, not repeated) is simple.
bool IsSimplePolygon(std::span<const Eigen::Vector2d> polygon);

enum class Side { kInside, kBoundary, kOutside };

// Where point lies relative to the simple polygon.
Side PolygonSide(std::span<const Eigen::Vector2d> polygon, const Eigen::Vector2d& point);

}  // namespace fleetmap

#endif  // FLEETMAP_CORE_SCENARIO_EXACT_PREDICATES_H_

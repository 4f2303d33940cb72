#ifndef FLEETMAP_CORE_SCENARIO_SCENARIO_GEOMETRY_H_
#define FLEETMAP_CORE_SCENARIO_SCENARIO_GEOMETRY_H_

#include <optional>
#include <span>
#include <vector>

#include <Eigen/Core>

#include "core/map/hybrid_map.h"
#include "core/scenario/scenario.h"

namespace fleetmap {

// A transmitter of the scenario as a receiver sees it: the physical one, or
// the mirror image of a physical one at a reflecting segment (a virtual
// transmitter of a single reflection, thesis 2.1.1, 4.1).
struct SceneTransmitter {
  TransmitterId id = 0;  // physical: as in the file; virtual: assigned
  std::string name;      // "Tx0", "vTx3" (reflector id 3)
  bool is_virtual = false;
  Eigen::Vector2d position = Eigen::Vector2d::Zero();
  TransmitterId physical_id = 0;  // the physical transmitter it images
  int segment = -1;               // index of the reflecting segment, if virtual
  double clock_offset_m = 0.0;    // c * tau_0 of the physical transmitter
};

// Geometry queries on a scenario with CGAL's exact-predicates kernel: a
// segment test never misses or invents a crossing through rounding. Points
// given to it must be finite.
class ScenarioGeometry {
 public:
  explicit ScenarioGeometry(const Scenario& scenario);

  const Scenario& scenario() const { return scenario_; }
  // Physical transmitters, then one virtual transmitter per physical
  // transmitter and reflecting segment (segments in reflector-id order), ids
  // following the largest physical id.
  const std::vector<SceneTransmitter>& transmitters() const { return transmitters_; }

  // Whether the straight path a-b touches no blocking segment, except the
  // segment with index `ignore` (-1: none).
  bool IsClear(const Eigen::Vector2d& a, const Eigen::Vector2d& b, int ignore = -1) const;

  // The physical transmitter a scene transmitter belongs to (itself if
  // physical).
  const SceneTransmitter& Physical(const SceneTransmitter& transmitter) const;

  // Line of sight from a receiver at `point` to the transmitter: a physical
  // one when the direct path is clear; a virtual one when the path to its
  // mirror image crosses the reflecting segment itself (the reflection point
  // lies on the segment) and both legs, transmitter to reflection point and
  // reflection point to receiver, are clear.
  bool IsVisible(const SceneTransmitter& transmitter, const Eigen::Vector2d& point) const;

  // Inside the walkable polygon and outside every obstacle (boundaries are
  // not walkable).
  bool IsWalkable(const Eigen::Vector2d& point) const;

  // The true hybrid map for hexagons of side hex_side_m (thesis 4.2's "true
  // map template"): every hexagon whose centre is walkable, with one ideal
  // observation per transmitter at the centre (seen 1 or not seen 1); the
  // transmitters that are visible from at least one such hexagon, at their
  // true positions with zero covariance. Frame "<scenario name>/world".
  HybridMap TrueMap(double hex_side_m) const;

 private:
  const Scenario& scenario_;
  std::vector<SceneTransmitter> transmitters_;
};

// Mirror image of point at the line through a and b.
Eigen::Vector2d MirrorAtLine(const Eigen::Vector2d& point, const Eigen::Vector2d& a,
                             const Eigen::Vector2d& b);

}  // namespace fleetmap

#endif  // FLEETMAP_CORE_SCENARIO_SCENARIO_GEOMETRY_H_

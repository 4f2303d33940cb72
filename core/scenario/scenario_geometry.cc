#include "core/scenario/scenario_geometry.h"

#include <algorithm>
#include <cmath>

#include "core/common/result.h"
#include "core/scenario/exact_predicates.h"

namespace fleetmap {

Eigen::Vector2d MirrorAtLine(const Eigen::Vector2d& point, const Eigen::Vector2d& a,
                             const Eigen::Vector2d& b) {
  const Eigen::Vector2d d = (b - a).normalized();
  const Eigen::Vector2d foot = a + d * d.dot(point - a);
  return 2.0 * foot - point;
}

ScenarioGeometry::ScenarioGeometry(const Scenario& scenario) : scenario_(scenario) {
  TransmitterId next = 0;
  for (const ScenarioTransmitter& t : scenario.transmitters) {
    transmitters_.push_back({t.id, t.name, false, t.position, t.id, -1, t.clock_offset_m});
    next = std::max(next, t.id + 1);
  }
  // Reflecting segments in reflector-id order, so that vTx<k> images at
  // reflector k and ids follow the same order.
  std::vector<int> reflectors;
  for (int s = 0; s < static_cast<int>(scenario.segments.size()); ++s) {
    if (scenario.segments[s].reflecting) reflectors.push_back(s);
  }
  std::sort(reflectors.begin(), reflectors.end(), [&](int a, int b) {
    return scenario.segments[a].reflector_id < scenario.segments[b].reflector_id;
  });
  const bool several = scenario.transmitters.size() > 1;
  for (const ScenarioTransmitter& t : scenario.transmitters) {
    for (const int s : reflectors) {
      const ScenarioSegment& seg = scenario.segments[s];
      std::string name = "vTx" + std::to_string(seg.reflector_id);
      if (several) name += "-" + t.name;
      transmitters_.push_back({next++, std::move(name), true,
                               MirrorAtLine(t.position, seg.a, seg.b), t.id, s, t.clock_offset_m});
    }
  }
}

const SceneTransmitter& ScenarioGeometry::Physical(const SceneTransmitter& transmitter) const {
  // Physical transmitters come first, in scenario order.
  for (const SceneTransmitter& t : transmitters_) {
    if (!t.is_virtual && t.id == transmitter.physical_id) return t;
  }
  FLEETMAP_CHECK(false, "no physical transmitter " + std::to_string(transmitter.physical_id));
  return transmitter;
}

bool ScenarioGeometry::IsClear(const Eigen::Vector2d& a, const Eigen::Vector2d& b,
                               int ignore) const {
  for (int s = 0; s < static_cast<int>(scenario_.segments.size()); ++s) {
    if (s == ignore) continue;
    if (SegmentsIntersect(a, b, scenario_.segments[s].a, scenario_.segments[s].b)) return false;
  }
  return true;
}

bool ScenarioGeometry::IsVisible(const SceneTransmitter& transmitter,
                                 const Eigen::Vector2d& point) const {
  if (!transmitter.is_virtual) return IsClear(point, transmitter.position);
  const ScenarioSegment& seg = scenario_.segments[transmitter.segment];
  // The path to the mirror image must cross the reflecting segment itself.
  if (!SegmentsIntersect(point, transmitter.position, seg.a, seg.b)) return false;
  // Reflection point: where the path meets the segment's line.
  const Eigen::Vector2d d = transmitter.position - point;
  const Eigen::Vector2d e = seg.b - seg.a;
  const double denom = d.x() * e.y() - d.y() * e.x();
  if (denom == 0.0) return false;  // path along the wall: no reflection
  const Eigen::Vector2d w = seg.a - point;
  const double t = (w.x() * e.y() - w.y() * e.x()) / denom;
  const Eigen::Vector2d reflection = point + t * d;
  const Eigen::Vector2d& physical = Physical(transmitter).position;
  return IsClear(physical, reflection, transmitter.segment) &&
         IsClear(reflection, point, transmitter.segment);
}

bool ScenarioGeometry::IsWalkable(const Eigen::Vector2d& point) const {
  if (PolygonSide(scenario_.walkable_area, point) != Side::kInside) return false;
  for (const auto& obstacle : scenario_.obstacles) {
    if (PolygonSide(obstacle, point) != Side::kOutside) return false;
  }
  return true;
}

HybridMap ScenarioGeometry::TrueMap(double hex_side_m) const {
  HybridMap map;
  map.frame_id = scenario_.name + "/world";
  map.agent_id = "truth";
  map.visibility = VisibilityMap(hex_side_m);
  const HexGrid& grid = map.visibility.grid();
  Eigen::Vector2d lo = scenario_.walkable_area.front();
  Eigen::Vector2d hi = lo;
  for (const Eigen::Vector2d& p : scenario_.walkable_area) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  // Axial bounds of the box: enough cells around each corner.
  int q_lo = 0, q_hi = 0, r_lo = 0, r_hi = 0;
  bool first = true;
  for (const Eigen::Vector2d& corner :
       {lo, hi, Eigen::Vector2d(lo.x(), hi.y()), Eigen::Vector2d(hi.x(), lo.y())}) {
    const HexCell c = grid.PointToCell(corner);
    q_lo = first ? c.q : std::min(q_lo, c.q);
    q_hi = first ? c.q : std::max(q_hi, c.q);
    r_lo = first ? c.r : std::min(r_lo, c.r);
    r_hi = first ? c.r : std::max(r_hi, c.r);
    first = false;
  }
  std::vector<bool> ever_seen(transmitters_.size(), false);
  for (int r = r_lo - 1; r <= r_hi + 1; ++r) {
    for (int q = q_lo - 1; q <= q_hi + 1; ++q) {
      const Eigen::Vector2d center = grid.CellCenter({q, r});
      if (!IsWalkable(center)) continue;
      for (std::size_t k = 0; k < transmitters_.size(); ++k) {
        const bool seen = IsVisible(transmitters_[k], center);
        ever_seen[k] = ever_seen[k] || seen;
        map.visibility.Add({q, r}, transmitters_[k].id, seen ? 1.0 : 0.0, seen ? 0.0 : 1.0);
      }
    }
  }
  absl::flat_hash_map<TransmitterId, TransmitterId> keep;
  for (std::size_t k = 0; k < transmitters_.size(); ++k) {
    if (!ever_seen[k]) continue;
    const SceneTransmitter& t = transmitters_[k];
    Transmitter tx;
    tx.id = t.id;
    tx.kind = t.is_virtual ? TransmitterKind::kVirtual : TransmitterKind::kPhysical;
    tx.position = t.position;
    tx.clock_offset_m = t.clock_offset_m;
    map.transmitters.push_back(tx);
    keep[t.id] = t.id;
  }
  map.visibility = map.visibility.RenameTransmitters(keep);
  return map;
}

}  // namespace fleetmap

#include "core/scenario/scenario.h"

#include <cmath>
#include <sstream>

#include <absl/container/flat_hash_map.h>

#include "core/io/text_proto.h"
#include "core/scenario/exact_predicates.h"
#include "core/scenario/proto_geometry.h"
#include "idl/scenario.pb.h"

namespace fleetmap {
namespace {

std::string Str(double v) {
  std::ostringstream out;
  out << v;
  return out.str();
}

// Whether the straight leg a-b crosses or touches any segment.
const ScenarioSegment* Crossed(const Scenario& s, const Eigen::Vector2d& a,
                               const Eigen::Vector2d& b) {
  for (const ScenarioSegment& seg : s.segments) {
    if (SegmentsIntersect(a, b, seg.a, seg.b)) return &seg;
  }
  return nullptr;
}

bool Walkable(const Scenario& s, const Eigen::Vector2d& p) {
  if (PolygonSide(s.walkable_area, p) != Side::kInside) return false;
  for (const auto& obstacle : s.obstacles) {
    if (PolygonSide(obstacle, p) != Side::kOutside) return false;
  }
  return true;
}

Result<Scenario> FromProto(const proto::Scenario& m) {
  Scenario s;
  s.name = m.name();
  s.description = m.description();
  s.thesis_room = m.thesis_room();
  absl::flat_hash_map<std::uint32_t, std::string> reflector_ids;
  const auto claim_reflector = [&](std::uint32_t id, const std::string& field) -> Status {
    const auto [it, inserted] = reflector_ids.try_emplace(id, field);
    if (!inserted) {
      return Error(field + ".id: value " + std::to_string(id) + " is already used by " +
                   it->second);
    }
    return {};
  };

  for (int i = 0; i < m.walls_size(); ++i) {
    const std::string field = "walls[" + std::to_string(i) + "]";
    const proto::Wall& w = m.walls(i);
    auto a = ReadPoint(w.a(), field + ".a");
    if (!a) return Error(a.error());
    auto b = ReadPoint(w.b(), field + ".b");
    if (!b) return Error(b.error());
    if (*a == *b) return Error(field + ": a and b coincide, the wall has length 0");
    const bool reflecting = !w.has_reflecting() || w.reflecting();
    if (reflecting) {
      if (auto st = claim_reflector(w.id(), field); !st) return Error(st.error());
    }
    s.segments.push_back({*a, *b, reflecting, w.id(), "wall " + std::to_string(w.id())});
  }
  for (int i = 0; i < m.obstacles_size(); ++i) {
    const std::string field = "obstacles[" + std::to_string(i) + "]";
    const proto::Obstacle& o = m.obstacles(i);
    auto polygon = ReadPolygon(o.vertices(), field + ".vertices");
    if (!polygon) return Error(polygon.error());
    const std::size_t n = polygon->size();
    const std::size_t first = s.segments.size();
    for (std::size_t e = 0; e < n; ++e) {
      s.segments.push_back({(*polygon)[e], (*polygon)[(e + 1) % n], false, 0,
                            "obstacle " + (o.name().empty() ? std::to_string(i) : o.name()) +
                                " edge " + std::to_string(e)});
    }
    for (int k = 0; k < o.reflecting_edges_size(); ++k) {
      const std::string kf = field + ".reflecting_edges[" + std::to_string(k) + "]";
      const auto& edge = o.reflecting_edges(k);
      if (edge.edge() >= n) {
        return Error(kf + ".edge: value " + std::to_string(edge.edge()) + " is not below " +
                     std::to_string(n) + " (the number of edges)");
      }
      ScenarioSegment& seg = s.segments[first + edge.edge()];
      if (seg.reflecting)
        return Error(kf + ".edge: edge " + std::to_string(edge.edge()) + " listed twice");
      if (auto st = claim_reflector(edge.id(), kf); !st) return Error(st.error());
      seg.reflecting = true;
      seg.reflector_id = edge.id();
    }
    s.obstacles.push_back(std::move(*polygon));
  }

  absl::flat_hash_map<std::uint32_t, int> tx_ids;
  for (int i = 0; i < m.transmitters_size(); ++i) {
    const std::string field = "transmitters[" + std::to_string(i) + "]";
    const auto& t = m.transmitters(i);
    if (const auto [it, inserted] = tx_ids.try_emplace(t.id(), i); !inserted) {
      return Error(field + ".id: value " + std::to_string(t.id()) + " duplicates transmitters[" +
                   std::to_string(it->second) + "].id");
    }
    auto p = ReadPoint(t.position(), field + ".position");
    if (!p) return Error(p.error());
    if (t.has_clock_offset_m() && !std::isfinite(t.clock_offset_m())) {
      return Error(field + ".clock_offset_m: value " + Str(t.clock_offset_m()) + " is not finite");
    }
    s.transmitters.push_back({t.id(), t.name().empty() ? "Tx" + std::to_string(t.id()) : t.name(),
                              *p, t.clock_offset_m()});
  }

  auto walkable = ReadPolygon(m.walkable_area(), "walkable_area");
  if (!walkable) return Error(walkable.error());
  s.walkable_area = std::move(*walkable);

  absl::flat_hash_map<std::uint32_t, int> track_ids;
  for (int i = 0; i < m.tracks_size(); ++i) {
    const std::string field = "tracks[" + std::to_string(i) + "]";
    const proto::Track& t = m.tracks(i);
    if (const auto [it, inserted] = track_ids.try_emplace(t.id(), i); !inserted) {
      return Error(field + ".id: value " + std::to_string(t.id()) + " duplicates tracks[" +
                   std::to_string(it->second) + "].id");
    }
    ScenarioTrack track;
    track.id = t.id();
    track.name = t.name().empty() ? "track " + std::to_string(t.id()) : t.name();
    if (t.has_speed_mps()) {
      if (!std::isfinite(t.speed_mps()) || t.speed_mps() <= 0.0) {
        return Error(field + ".speed_mps: value " + Str(t.speed_mps()) + " must be finite and > 0");
      }
      track.speed_mps = t.speed_mps();
    }
    if (t.waypoints_size() < 2) {
      return Error(field + ".waypoints: " + std::to_string(t.waypoints_size()) +
                   " waypoints, a track needs 2");
    }
    for (int k = 0; k < t.waypoints_size(); ++k) {
      const std::string kf = field + ".waypoints[" + std::to_string(k) + "]";
      auto p = ReadPoint(t.waypoints(k), kf);
      if (!p) return Error(p.error());
      if (!Walkable(s, *p)) {
        return Error(kf + ": (" + Str(p->x()) + ", " + Str(p->y()) +
                     ") is not in the walkable area");
      }
      if (!track.waypoints.empty()) {
        if (const ScenarioSegment* seg = Crossed(s, track.waypoints.back(), *p)) {
          return Error(kf + ": the leg from waypoint " + std::to_string(k - 1) + " crosses " +
                       seg->label);
        }
      }
      track.waypoints.push_back(*p);
    }
    s.tracks.push_back(std::move(track));
  }
  return s;
}

}  // namespace

double ScenarioTrack::LengthM() const {
  double length = 0.0;
  for (std::size_t i = 1; i < waypoints.size(); ++i)
    length += (waypoints[i] - waypoints[i - 1]).norm();
  return length;
}

const ScenarioTrack* Scenario::FindTrack(std::uint32_t id) const {
  for (const ScenarioTrack& t : tracks) {
    if (t.id == id) return &t;
  }
  return nullptr;
}

Result<Scenario> ReadScenarioFile(const std::filesystem::path& path) {
  proto::Scenario message;
  if (Status s = ReadTextProtoFile(path, message); !s) return Error(s.error());
  Result<Scenario> scenario = FromProto(message);
  if (!scenario) return Error(path.string() + ": " + scenario.error());
  return scenario;
}

}  // namespace fleetmap

#include "core/simulation/synthetic_maps.h"

#include <cmath>
#include <numbers>
#include <utility>
#include <vector>

namespace fleetmap {

Rigid2d RandomRigid(std::mt19937& rng, double max_translation_m) {
  std::uniform_real_distribution<double> angle(-std::numbers::pi, std::numbers::pi);
  std::uniform_real_distribution<double> t(-max_translation_m, max_translation_m);
  return Rigid2d(angle(rng), Eigen::Vector2d(t(rng), t(rng)));
}

HybridMap AgentView(const HybridMap& world, const Rigid2d& agent_from_world, const std::string& id,
                    std::uint64_t revision, double fraction) {
  HybridMap part = world;
  part.visibility = VisibilityMap(world.visibility.hex_side_m());
  const auto& cells = world.visibility.cells();
  const auto n = static_cast<std::size_t>(fraction * static_cast<double>(cells.size()));
  for (std::size_t i = 0; i < n; ++i) {
    for (const TxCounters& c : cells[i].counters) {
      part.visibility.Add(cells[i].cell, c.id, c.seen, c.not_seen);
    }
  }
  HybridMap map = TransformHybridMap(part, agent_from_world);
  map.agent_id = id;
  map.frame_id = id + "/map";
  map.revision = revision;
  return map;
}

HybridMap RandomWorldMap(std::mt19937& rng, int num_transmitters, double extent_m,
                         double min_separation_m, double walk_radius_m, double hex_side_m,
                         int num_bounded) {
  HybridMap map;
  map.frame_id = "world";
  map.agent_id = "test";
  map.visibility = VisibilityMap(hex_side_m);
  std::uniform_real_distribution<double> coord(-extent_m, extent_m);
  while (static_cast<int>(map.transmitters.size()) < num_transmitters) {
    const Eigen::Vector2d p(coord(rng), coord(rng));
    bool far = true;
    for (const Transmitter& t : map.transmitters)
      far &= (t.position - p).norm() >= min_separation_m;
    if (!far) continue;
    Transmitter t;
    t.id = static_cast<TransmitterId>(map.transmitters.size() * 3 + 1);
    t.position = p;
    t.covariance = Eigen::Matrix2d::Identity() * 0.01;
    map.transmitters.push_back(t);
  }
  // Visibility: transmitter k is seen where n_k . x < c_k.
  std::uniform_real_distribution<double> angle(-std::numbers::pi, std::numbers::pi);
  std::uniform_real_distribution<double> offset(-walk_radius_m / 2, walk_radius_m / 2);
  std::vector<std::pair<Eigen::Vector2d, double>> regions;
  for (std::size_t k = 0; k < map.transmitters.size(); ++k) {
    const double a = angle(rng);
    regions.emplace_back(Eigen::Vector2d(std::cos(a), std::sin(a)), offset(rng));
  }
  const HexGrid& grid = map.visibility.grid();
  const int n = static_cast<int>(walk_radius_m / hex_side_m) + 2;
  for (int q = -2 * n; q <= 2 * n; ++q) {
    for (int r = -2 * n; r <= 2 * n; ++r) {
      const Eigen::Vector2d c = grid.CellCenter({q, r});
      if (c.norm() > walk_radius_m) continue;
      for (std::size_t k = 0; k < map.transmitters.size(); ++k) {
        const bool bounded = num_bounded < 0 || static_cast<int>(k) < num_bounded;
        const bool seen = !bounded || regions[k].first.dot(c) < regions[k].second;
        map.visibility.Add({q, r}, map.transmitters[k].id, seen ? 2.0 : 0.0, seen ? 0.0 : 2.0);
      }
    }
  }
  return map;
}

}  // namespace fleetmap

#include "tests/testing/test_maps.h"

#include <numbers>

#include <absl/container/flat_hash_set.h>
#include <gtest/gtest.h>

namespace fleetmap::testing {

VisibilityMap RandomVisibilityMap(std::mt19937& rng, double hex_side_m, int num_cells,
                                  const std::vector<TransmitterId>& ids, bool sparse) {
  VisibilityMap map(hex_side_m);
  const HexGrid& grid = map.grid();
  const double radius = hex_side_m * std::sqrt(static_cast<double>(num_cells)) * 1.2;
  std::uniform_real_distribution<double> coord(-radius, radius);
  std::uniform_real_distribution<double> count(0.0, 4.0);
  std::bernoulli_distribution keep(sparse ? 0.7 : 1.0);
  absl::flat_hash_set<std::uint64_t> used;
  while (static_cast<int>(map.num_cells()) < num_cells) {
    const HexCell cell = grid.PointToCell(coord(rng), coord(rng));
    if (!used.insert(CellKey(cell)).second) continue;
    bool any = false;
    for (const TransmitterId id : ids) {
      if (!keep(rng)) continue;
      map.Add(cell, id, std::round(count(rng)), std::round(count(rng)));
      any = true;
    }
    if (!any) map.Add(cell, ids.front(), 1.0, 0.0);
  }
  return map;
}

Scenario ShippedScenario(const std::string& name) {
  Result<Scenario> s =
      ReadScenarioFile(std::string(FLEETMAP_SOURCE_DIR "/config/scenarios/") + name + ".txtpb");
  if (!s) {
    ADD_FAILURE() << s.error();
    return {};
  }
  return *s;
}

}  // namespace fleetmap::testing

#include "core/simulation/synthetic_maps.h"

#include <map>
#include <random>

#include <gtest/gtest.h>

namespace fleetmap {
namespace {

// Per transmitter id: (cells where it is seen, cells where it is not).
std::map<TransmitterId, std::pair<int, int>> SeenCells(const HybridMap& map) {
  std::map<TransmitterId, std::pair<int, int>> out;
  for (const auto& cell : map.visibility.cells()) {
    for (const TxCounters& c : cell.counters) {
      (c.seen > 0.0 ? out[c.id].first : out[c.id].second) += 1;
    }
  }
  return out;
}

// num_bounded keeps the random draws (the same transmitters) and makes the
// transmitters from num_bounded on visible in every cell; the first ones keep
// their half-plane.
TEST(SyntheticMapsTest, OnlyTheFirstNumBoundedTransmittersHaveABoundary) {
  std::mt19937 rng_all(5), rng_some(5);
  const HybridMap all = RandomWorldMap(rng_all, 6, 20.0, 3.0, 15.0, 1.0);
  const HybridMap some = RandomWorldMap(rng_some, 6, 20.0, 3.0, 15.0, 1.0, 2);
  ASSERT_EQ(all.transmitters.size(), 6u);
  ASSERT_EQ(some.transmitters.size(), 6u);
  for (std::size_t k = 0; k < 6; ++k) {
    EXPECT_EQ(all.transmitters[k].position, some.transmitters[k].position);
  }
  EXPECT_EQ(all.visibility.num_cells(), some.visibility.num_cells());
  const auto seen_all = SeenCells(all);
  const auto seen_some = SeenCells(some);
  const int cells = static_cast<int>(some.visibility.num_cells());
  for (std::size_t k = 0; k < 6; ++k) {
    const TransmitterId id = some.transmitters[k].id;
    if (k < 2) {
      EXPECT_EQ(seen_some.at(id), seen_all.at(id)) << "transmitter " << k;
      EXPECT_GT(seen_some.at(id).second, 0) << "transmitter " << k;
    } else {
      EXPECT_EQ(seen_some.at(id), std::make_pair(cells, 0)) << "transmitter " << k;
    }
  }
  // Without num_bounded every transmitter's half-plane cuts the disc here.
  for (const auto& [id, counts] : seen_all) {
    EXPECT_GT(counts.first, 0) << id;
    EXPECT_GT(counts.second, 0) << id;
  }
}

}  // namespace
}  // namespace fleetmap

#include "tests/testing/test_maps.h"

#include <numbers>
#include <utility>

#include <absl/container/flat_hash_set.h>
#include <gtest/gtest.h>

#include "core/io/options_file.h"
#include "core/scenario/scenario_geometry.h"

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

namespace {

// What read(config/<relative>) returns, or T{} after failing the test.
template <typename T, typename Read>
T ShippedOrFail(Read read, const std::string& relative) {
  Result<T> r = read(std::string(FLEETMAP_SOURCE_DIR "/config/") + relative);
  if (!r) {
    ADD_FAILURE() << r.error();
    return {};
  }
  return *std::move(r);
}

}  // namespace

Scenario ShippedScenario(const std::string& name) {
  return ShippedOrFail<Scenario>([](const std::string& path) { return ReadScenarioFile(path); },
                                 "scenarios/" + name + ".txtpb");
}

MatchingOptions ShippedMatchingOptions(const std::string& name) {
  return ShippedOrFail<MatchingOptions>(
      [](const std::string& path) { return ReadMatchingOptionsFile(path); }, name + ".txtpb");
}

double TrackPair::TurnDeg(const MatchResult& match) const {
  return std::abs(NormalizeAngle(match.user_from_prior.angle() - truth.angle())) * 180.0 /
         std::numbers::pi;
}

ChannelSlamOptions SlamDefaultsUntil20261224() {
  ChannelSlamOptions options = ThesisEvaluationOptions{}.slam;
  options.regularization = 0.0;
  options.transmitter_particles = 200;
  options.count_before_first_sighting = false;
  return options;
}

TrackPair BuildTrackPair(const Scenario& scenario, std::uint32_t user_track,
                         std::uint32_t prior_track, const ChannelSlamOptions& slam) {
  const ScenarioGeometry geometry(scenario);
  ThesisEvaluationOptions options;
  options.slam = slam;
  EXPECT_EQ(options.slam.hex_sides_m[1], 1.0);
  TrackPair pair;
  const ScenarioTrack* user = scenario.FindTrack(user_track);
  const ScenarioTrack* prior = scenario.FindTrack(prior_track);
  if (user == nullptr || prior == nullptr) {
    ADD_FAILURE() << "no track " << user_track << " or " << prior_track;
    return pair;
  }
  pair.user = BuildTrackMap(geometry, *user, options);
  pair.prior = BuildTrackMap(geometry, *prior, options);
  EXPECT_EQ(pair.user.per_hex.size(), 3u);
  EXPECT_EQ(pair.prior.per_hex.size(), 3u);
  pair.truth = pair.user.world_from_map.inverse() * pair.prior.world_from_map;
  return pair;
}

void ExpectSameWorld(const Scenario& a, const Scenario& b) {
  ASSERT_EQ(a.segments.size(), b.segments.size());
  for (std::size_t i = 0; i < a.segments.size(); ++i) {
    EXPECT_EQ(a.segments[i].a, b.segments[i].a) << i;
    EXPECT_EQ(a.segments[i].b, b.segments[i].b) << i;
    EXPECT_EQ(a.segments[i].reflecting, b.segments[i].reflecting) << i;
  }
  EXPECT_EQ(a.obstacles, b.obstacles);
  ASSERT_EQ(a.transmitters.size(), b.transmitters.size());
  for (std::size_t i = 0; i < a.transmitters.size(); ++i) {
    EXPECT_EQ(a.transmitters[i].position, b.transmitters[i].position) << i;
  }
  EXPECT_EQ(a.walkable_area, b.walkable_area);
}

}  // namespace fleetmap::testing

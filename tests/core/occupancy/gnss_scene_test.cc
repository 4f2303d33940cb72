#include "core/occupancy/gnss_scene.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <numeric>
#include <string>

#include <gtest/gtest.h>

#include "core/occupancy/gnss_mapper.h"
#include "tests/testing/temp_dir.h"

namespace fleetmap::occupancy {
namespace {

// A street between two 20 m buildings; the walker goes along it, one
// satellite straight overhead (never blocked) and one low in the east
// (blocked by the eastern building for the whole walk).
constexpr char kScene[] = R"pb(
  name: "street"
  origin { latitude_deg: 48.0 longitude_deg: 11.0 height_m: 500.0 }
  start_time: "2026-06-01T10:00:00Z"
  epoch_period_s: 1.0
  seed: 3
  cell_m: 2.0
  map_height_m: 24.0
  snr { los_mean_db: 45.0 rician_k: 2.0 nlos_offset_db: 18.0 nlos_sigma_db: 5.0 }
  fix { hdop: 1.0 uere_m: 2.0 }
  buildings {
    name: "west"
    height_m: 20.0
    footprint { x: -20 y: 0 }
    footprint { x: -5 y: 0 }
    footprint { x: -5 y: 100 }
    footprint { x: -20 y: 100 }
  }
  buildings {
    name: "east"
    height_m: 20.0
    footprint { x: 5 y: 0 }
    footprint { x: 20 y: 0 }
    footprint { x: 20 y: 100 }
    footprint { x: 5 y: 100 }
  }
  satellites { constellation: "GPS" svid: 1 elevation_deg: 89 azimuth_deg: 0 }
  satellites { constellation: "GALILEO" svid: 2 elevation_deg: 30 azimuth_deg: 90 }
  receivers {
    id: "walker"
    speed_m_per_s: 1.0
    antenna_height_m: 1.5
    path { x: 0 y: 10 }
    path { x: 0 y: 90 }
  }
)pb";

class GnssSceneTest : public ::testing::Test {
 protected:
  std::filesystem::path Write(const std::string& text) {
    const std::filesystem::path path = dir_.path() / "scene.txtpb";
    std::ofstream(path) << text;
    return path;
  }
  fleetmap::testing::ScopedTempDir dir_;
};

TEST_F(GnssSceneTest, SimulatesLineOfSightAndBlockedSignalsWithTheirModels) {
  const auto scene = ReadGnssSceneFile(Write(kScene));
  ASSERT_TRUE(scene) << scene.error();
  const std::vector<SimulatedLog> logs = SimulateGnss(*scene);
  ASSERT_EQ(logs.size(), 1u);
  ASSERT_EQ(logs[0].epochs.size(), 81u);  // 80 m at 1 m/s, both ends
  double zenith = 0, east = 0;
  for (const gnss::GnssEpoch& e : logs[0].epochs) {
    ASSERT_EQ(e.satellites.size(), 2u);
    zenith += *e.satellites[0].snr_dbhz;
    east += *e.satellites[1].snr_dbhz;
    EXPECT_EQ(e.hdop, 1.0);
  }
  zenith /= 81.0;
  east /= 81.0;
  // Rician K = 2 around 45 dB (its mean in dB lies a little below), and the
  // blocked one 18 dB lower.
  EXPECT_NEAR(zenith, 44.0, 2.0);
  EXPECT_NEAR(east, 27.0, 2.0);
  // Fixes: through WGS-84 and back, within the simulated error (1.41 m per axis).
  const auto fixes =
      FixesInEnu(logs[0].epochs,
                 {scene->origin_latitude_deg, scene->origin_longitude_deg, scene->origin_height_m});
  double sq = 0;
  for (std::size_t t = 0; t < fixes.size(); ++t) {
    ASSERT_TRUE(fixes[t]);
    EXPECT_NEAR(fixes[t]->z(), 1.5, 1e-6);
    sq += (*fixes[t] - logs[0].truth[t]).head<2>().squaredNorm();
  }
  EXPECT_NEAR(std::sqrt(sq / 81.0), 2.0, 0.5);  // DRMS = HDOP x UERE
  // Reproducible from the seed.
  const std::vector<SimulatedLog> again = SimulateGnss(*scene);
  EXPECT_EQ(again[0].epochs[40].satellites[1].snr_dbhz, logs[0].epochs[40].satellites[1].snr_dbhz);
  EXPECT_EQ(again[0].epochs[40].fix->latitude_deg, logs[0].epochs[40].fix->latitude_deg);
}

TEST_F(GnssSceneTest, TruthAndGridCoverTheBuildings) {
  const auto scene = ReadGnssSceneFile(Write(kScene));
  ASSERT_TRUE(scene) << scene.error();
  const VoxelGrid grid = SceneGrid(*scene);
  EXPECT_EQ(grid.nz(), 12);
  EXPECT_LE(grid.origin().x(), -20.0 - 24.0);
  const auto occupied = TrueOccupiedCells(*scene, grid);
  // 2 buildings of 15 x 100 m, 20 m high, in 2 m cells: about 2 x 7.5 x 50 x 10.
  EXPECT_NEAR(static_cast<double>(occupied.size()), 2 * 7.5 * 50 * 10, 2 * 50 * 10);
  EXPECT_TRUE(occupied.contains(grid.Index(
      grid.CellOf({10, 50, 5}).x(), grid.CellOf({10, 50, 5}).y(), grid.CellOf({10, 50, 5}).z())));
  EXPECT_FALSE(scene->Occupied({0, 50, 5}));
  EXPECT_FALSE(scene->Occupied({10, 50, 21}));
}

// The zenith satellite's rays clear the street's air all the way up; the
// eastern one's end at the eastern building's wall, so the air over its roof
// is crossed by no line of sight (only by rays the building already blocked).
TEST_F(GnssSceneTest, LineOfSightCellsEndAtTheFirstObstacle) {
  const auto scene = ReadGnssSceneFile(Write(kScene));
  ASSERT_TRUE(scene) << scene.error();
  const VoxelGrid grid = SceneGrid(*scene);
  const auto cell = [&](double x, double y, double z) {
    const Eigen::Vector3i c = grid.CellOf({x, y, z});
    return grid.Index(c.x(), c.y(), c.z());
  };
  const auto occupied = TrueOccupiedCells(*scene, grid);
  const auto in_sight = LineOfSightCells(*scene, grid, 10.0);
  EXPECT_TRUE(in_sight.contains(cell(0, 50, 10)));   // over the walker
  EXPECT_TRUE(in_sight.contains(cell(3, 50, 3.2)));  // the eastern ray before the wall
  EXPECT_FALSE(occupied.contains(cell(10, 50, 23)));
  EXPECT_FALSE(in_sight.contains(cell(10, 50, 23)));   // the air over the eastern roof
  EXPECT_FALSE(in_sight.contains(cell(-3, 50, 3.2)));  // west: no satellite there
  for (const std::int64_t c : in_sight) EXPECT_FALSE(occupied.contains(c)) << c;
  // Above the eastern satellite's elevation only the zenith rays count.
  const auto high = LineOfSightCells(*scene, grid, 40.0);
  EXPECT_TRUE(high.contains(cell(0, 50, 10)));
  EXPECT_FALSE(high.contains(cell(3, 50, 3.2)));
  EXPECT_LT(high.size(), in_sight.size());
}

TEST_F(GnssSceneTest, EveryValidationRuleNamesTheField) {
  const std::string base = kScene;
  const auto replaced = [&](const std::string& from, const std::string& to) {
    std::string s = base;
    const auto at = s.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    return s.replace(at, from.size(), to);
  };
  const std::vector<std::pair<std::string, std::string>> cases{
      {replaced("seed: 3", "seed: 3 colour: 1"), "colour"},
      {replaced("cell_m: 2.0", "cell_m: 0"), "cell_m: 0 must be > 0"},
      {replaced("map_height_m: 24.0", "map_height_m: -1"), "map_height_m"},
      {replaced("epoch_period_s: 1.0", "epoch_period_s: 0"), "epoch_period_s"},
      {replaced("2026-06-01T10:00:00Z", "yesterday"), "start_time: \"yesterday\""},
      {replaced("2026-06-01T10:00:00Z", "2026-02-30T10:00:00Z"), "not a valid date"},
      {replaced("latitude_deg: 48.0", "latitude_deg: 91"), "origin"},
      {replaced("height_m: 20.0\n    footprint { x: -20", "height_m: 0\n    footprint { x: -20"),
       "buildings[0].height_m"},
      {replaced("footprint { x: -5 y: 0 }\n    footprint { x: -5 y: 100 }",
                "footprint { x: -5 y: 100 }\n    footprint { x: -5 y: 0 }"),
       "buildings[0].footprint: the polygon is not simple"},
      {replaced("constellation: \"GPS\"", "constellation: \"COMPASS\""),
       "satellites[0].constellation: \"COMPASS\""},
      {replaced("svid: 2", "svid: 99"), "satellites[1].svid: 99"},
      {replaced("svid: 2",
                "svid: 1 elevation_deg: 10 } satellites { constellation: \"GPS\" svid: 1"),
       "is already satellites[0]"},
      {replaced("path { x: 0 y: 10 }", "path { x: 10 y: 10 }"),
       "receivers[0].path[0]: (10, 10) is inside buildings[1]"},
      {replaced("path { x: 0 y: 90 }", ""), "receivers[0].path: 1 waypoints"},
      {replaced("speed_m_per_s: 1.0", "speed_m_per_s: 0"), "receivers[0].speed_m_per_s"},
      {replaced("antenna_height_m: 1.5", "antenna_height_m: 30"), "not below map_height_m"},
      {replaced("nlos_sigma_db: 5.0", "nlos_sigma_db: 0"), "snr.nlos_sigma_db"},
      {replaced("hdop: 1.0", "hdop: -1"), "fix.hdop"},
      {replaced("id: \"walker\"", "id: \"\""), "receivers[0].id: empty"},
  };
  for (const auto& [text, expected] : cases) {
    const auto scene = ReadGnssSceneFile(Write(text));
    ASSERT_FALSE(scene) << expected;
    EXPECT_NE(scene.error().find("scene.txtpb"), std::string::npos) << scene.error();
    EXPECT_NE(scene.error().find(expected), std::string::npos) << scene.error();
  }
}

TEST(GnssMapperTest, EvaluatesLayersAndAuc) {
  const VoxelGrid grid(Eigen::Vector3d::Zero(), 1.0, 2, 1, 2);
  LoopyBpResult bp;
  bp.cells = {0, 1, 2, 3};
  bp.p_occupied = {0.9, 0.2, 0.54, 0.46};
  const absl::flat_hash_set<std::int64_t> occupied{0, 3};
  const absl::flat_hash_set<std::int64_t> in_sight{1};
  const std::vector<LayerAccuracy> a = EvaluateOccupancy(grid, bp, occupied, &in_sight);
  ASSERT_EQ(a.size(), 3u);
  EXPECT_EQ(a[0].layer, 0);
  EXPECT_EQ(a[0].open_right, 1);  // cell 1 at 0.2
  EXPECT_EQ(a[0].occupied_right, 1);
  EXPECT_DOUBLE_EQ(a[0].auc, 1.0);
  EXPECT_EQ(a[0].near_half, 0);
  EXPECT_EQ(a[1].open_right, 0);  // cell 2 at 0.54 is wrong
  EXPECT_EQ(a[1].near_half, 2);   // 0.54 and 0.46: within 0.05 of 0.5
  EXPECT_EQ(a[1].occupied_right, 0);
  // Cell 2 is open above the occupied cell 0; cell 1 has nothing below.
  EXPECT_EQ(a[0].open_above_obstacle_observed, 0);
  EXPECT_EQ(a[1].open_above_obstacle_observed, 1);
  EXPECT_EQ(a[1].open_above_obstacle_right, 0);
  EXPECT_EQ(a[2].open_above_obstacle_observed, 1);
  EXPECT_DOUBLE_EQ(a[2].OpenAboveObstacleRate(), 0.0);
  EXPECT_DOUBLE_EQ(a[2].OpenElsewhereRate(), 1.0);
  // Cell 1 is in line of sight (and right), cell 2 is not (and wrong).
  EXPECT_EQ(a[2].open_in_sight_observed, 1);
  EXPECT_DOUBLE_EQ(a[2].OpenInSightRate(), 1.0);
  EXPECT_DOUBLE_EQ(a[2].OpenOutOfSightRate(), 0.0);
  EXPECT_EQ(EvaluateOccupancy(grid, bp, occupied)[2].open_in_sight_observed, 0);
  EXPECT_DOUBLE_EQ(a[1].auc, 0.0);
  EXPECT_EQ(a[2].layer, -1);
  EXPECT_EQ(a[2].open_observed + a[2].occupied_observed, 4);
  EXPECT_DOUBLE_EQ(a[2].auc, 0.75);  // 3 of the 4 (occupied, open) pairs in order
}

TEST(GnssMapperTest, TheHeightPriorFallsLinearlyFromTheFloorToTheTop) {
  const VoxelGrid grid(Eigen::Vector3d(0.0, 0.0, -2.0), 5.0, 3, 2, 4);
  for (int z = 0; z < 4; ++z) {  // 0.5 in the ground layer, 0.1 in the top one
    EXPECT_DOUBLE_EQ(HeightPrior(grid, grid.Index(2, 1, z), 0.5, 0.1), 0.5 - 0.4 * z / 3.0);
  }
  EXPECT_DOUBLE_EQ(HeightPrior(VoxelGrid(Eigen::Vector3d::Zero(), 1.0, 2, 2, 1), 3, 0.4, 0.1), 0.4);
  EXPECT_DOUBLE_EQ(HeightPrior(grid, grid.Index(0, 0, 2), 0.3, 0.3), 0.3);
  EXPECT_DEATH(HeightPrior(grid, 0, 0.5, 1.0), "in \\(0, 1\\)");
}

TEST(GnssMapperTest, TracesEveryFactorsRaysAsTheGridDoes) {
  const VoxelGrid grid(Eigen::Vector3d::Zero(), 2.0, 20, 20, 5);
  const std::vector<std::vector<Eigen::Vector3d>> particles = {
      SobolGaussianParticles({20.0, 20.0, 1.5}, Eigen::Matrix2d::Identity() * 4.0, 7),
      {{5.0, 30.0, 1.5}}};
  std::vector<SnrFactor> factors;
  std::vector<Eigen::Vector3d> directions;
  for (int s = 0; s < 40; ++s) {
    factors.push_back({s % 2, 1.0, 1.0, {99}, {1}});  // rays already there are replaced
    directions.push_back(SatelliteDirection(10.0 + 2.0 * s, 9.0 * s));
  }
  for (const int threads : {1, 2}) {
    TraceFactorRays(grid, particles, directions, factors, threads);
    for (std::size_t i = 0; i < factors.size(); ++i) {
      const auto& xs = particles[static_cast<std::size_t>(factors[i].epoch)];
      ASSERT_EQ(factors[i].num_rays(), xs.size());
      for (std::size_t k = 0; k < xs.size(); ++k) {
        std::vector<std::int64_t> expected;
        grid.TraceRay(xs[k], directions[i], expected);
        ASSERT_FALSE(expected.empty());
        const auto ray = factors[i].ray(k);
        EXPECT_EQ(std::vector<std::int64_t>(ray.begin(), ray.end()), expected)
            << "factor " << i << " ray " << k << ", " << threads << " threads";
      }
    }
  }
  directions.pop_back();
  EXPECT_DEATH(TraceFactorRays(grid, particles, directions, factors), "one direction per factor");
}

}  // namespace
}  // namespace fleetmap::occupancy

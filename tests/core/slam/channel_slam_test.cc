#include "core/slam/channel_slam.h"

#include <numbers>
#include <random>
#include <set>
#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "core/io/map_file.h"
#include "tests/testing/test_maps.h"

namespace fleetmap {
namespace {

using ::testing::HasSubstr;

class ChannelSlamTest : public ::testing::Test {
 protected:
  void SetUp() override {
    scenario_ = testing::ShippedScenario("symmetric_room");
    geometry_ = std::make_unique<ScenarioGeometry>(scenario_);
  }
  SimulatedRun Simulate(std::uint32_t track_id, std::uint64_t seed) const {
    SimulationOptions options;
    options.seed = seed;
    for (const ScenarioTrack& t : scenario_.tracks) {
      if (t.id == track_id) return SimulateTrack(*geometry_, t, options);
    }
    ADD_FAILURE() << "no track " << track_id;
    return {};
  }
  Scenario scenario_;
  std::unique_ptr<ScenarioGeometry> geometry_;
};

// The filter, fed measurements only, ends near the true position and puts
// every transmitter it is sure of within the 2 m of the thesis' criterion.
TEST_F(ChannelSlamTest, ConvergesOnTheDiamondTour) {
  const SimulatedRun run = Simulate(10, 5);
  ChannelSlam slam(ChannelSlamOptions{});
  for (const MeasurementEpoch& m : run.measurements) slam.Process(m);
  // The filter frame starts at the first position, so truth = filter + start.
  const Eigen::Vector2d start = run.truth.front().position;
  EXPECT_LT((slam.MeanPosition() + start - run.truth.back().position).norm(), 1.0);
  const std::vector<HybridMap> maps = slam.Maps("agent", 0.1);
  ASSERT_EQ(maps.size(), 3u);
  ASSERT_GE(maps[0].transmitters.size(), 5u);
  int reliable = 0;
  for (const Transmitter& t : maps[0].transmitters) {
    if (PositionStdDev(t) > 1.0) continue;
    ++reliable;
    const Eigen::Vector2d truth = geometry_->transmitters()[t.id].position;
    EXPECT_LT((t.position + start - truth).norm(), 2.0) << "transmitter " << t.id;
    EXPECT_FALSE(t.particles.empty());
  }
  EXPECT_GE(reliable, 5);
}

// The reliable transmitters (std <= 1 m) more than 2 m from the truth in
// the map of a run of the track.
int ReliableOff(const HybridMap& map, const SimulatedRun& run, const ScenarioGeometry& geometry) {
  const Eigen::Vector2d start = run.truth.front().position;
  int off = 0;
  for (const Transmitter& t : map.transmitters) {
    if (PositionStdDev(t) > 1.0) continue;
    if ((t.position + start - geometry.transmitters()[t.id].position).norm() > 2.0) ++off;
  }
  return off;
}

// Regularized resampling (docs/slam.md), the default since 2026-12-24, on
// the room: track 2 (a straight walk along the left wall, 14 m) on seeds
// 2-5. With the defaults until then (no regularization, 200 particles) the
// maps hold transmitters that are sure of themselves (std <= 1 m) and more
// than 2 m off, which the success criterion of 4.2 then counts against a
// merge.
TEST_F(ChannelSlamTest, RegularizedResamplingLeavesFewerTransmittersSureAndWrong) {
  int plain_off = 0, regularized_off = 0;
  for (std::uint64_t seed = 2; seed <= 5; ++seed) {
    const SimulatedRun run = Simulate(2, seed);
    for (const bool regularized : {false, true}) {
      ChannelSlamOptions options =
          regularized ? ChannelSlamOptions{} : testing::SlamDefaultsUntil20261224();
      options.seed = seed;
      ChannelSlam slam(options);
      for (const MeasurementEpoch& m : run.measurements) slam.Process(m);
      const int off = ReliableOff(slam.Maps("agent", 0.1)[1], run, *geometry_);
      (regularized ? regularized_off : plain_off) += off;
    }
  }
  EXPECT_GE(plain_off, 3);
  EXPECT_LE(regularized_off, 1);
}

TEST_F(ChannelSlamTest, StartsAtTheOriginOfItsOwnFrame) {
  const SimulatedRun run = Simulate(13, 1);
  ChannelSlam slam(ChannelSlamOptions{});
  slam.Process(run.measurements.front());
  EXPECT_EQ(slam.MeanPosition(), Eigen::Vector2d::Zero());
}

TEST_F(ChannelSlamTest, FillsOneVisibilityMapPerHexSizeFromTheSameRun) {
  const SimulatedRun run = Simulate(4, 2);
  ChannelSlam slam(ChannelSlamOptions{});
  for (const MeasurementEpoch& m : run.measurements) slam.Process(m);
  const std::vector<HybridMap> maps = slam.Maps("agent", 0.1);
  ASSERT_EQ(maps.size(), 3u);
  EXPECT_EQ(maps[0].visibility.hex_side_m(), 2.0);
  EXPECT_EQ(maps[2].visibility.hex_side_m(), 0.5);
  EXPECT_LT(maps[0].visibility.num_cells(), maps[1].visibility.num_cells());
  EXPECT_LT(maps[1].visibility.num_cells(), maps[2].visibility.num_cells());
  // Same transmitters in every map (4.1: a fair comparison of hex sizes).
  for (std::size_t k = 0; k < maps[0].transmitters.size(); ++k) {
    EXPECT_EQ(maps[0].transmitters[k].position, maps[2].transmitters[k].position);
  }
  // Weighted counters (3.9, 3.10): Tx0, seen almost everywhere, has far more
  // seen than not-seen weight.
  const auto totals = maps[1].visibility.Totals();
  EXPECT_GT(totals.at(0).first, 5.0 * totals.at(0).second);
  // Every map is a valid map file.
  EXPECT_TRUE(FromProto(ToProto(maps[2])));
}

TEST_F(ChannelSlamTest, SameSeedSameMap) {
  const SimulatedRun run = Simulate(13, 3);
  std::string first;
  for (int repeat = 0; repeat < 2; ++repeat) {
    ChannelSlam slam(ChannelSlamOptions{});
    for (const MeasurementEpoch& m : run.measurements) slam.Process(m);
    const std::string bytes = ToProto(slam.Maps("agent", 0.1)[1]).SerializeAsString();
    if (repeat == 0)
      first = bytes;
    else
      EXPECT_EQ(bytes, first);
  }
}

// Decision (docs/method.md, "Counting visibility"): a transmitter first
// detected late is counted as not seen where the walk was before. Track 4
// with vTx1's components held back for the first 10 s; the filter's draws do
// not depend on the counting, so with the same seed only the not-seen
// counters of the late transmitter differ.
TEST_F(ChannelSlamTest, ATransmitterDetectedLateIsCountedAsNotSeenWhereTheWalkWasBefore) {
  SimulatedRun run = Simulate(4, 2);
  constexpr TransmitterId kLate = 1;
  for (std::size_t k = 0; k < 100 && k < run.measurements.size(); ++k) {
    std::erase_if(run.measurements[k].components,
                  [](const SignalComponent& c) { return c.track_id == kLate; });
  }
  std::vector<VisibilityMap> maps;
  for (const bool count_before : {false, true}) {
    ChannelSlamOptions options;
    options.count_before_first_sighting = count_before;
    ChannelSlam slam(options);
    for (const MeasurementEpoch& m : run.measurements) slam.Process(m);
    maps.push_back(slam.Maps("agent", 0.1)[1].visibility);
  }
  const auto before = maps[0].Totals(), after = maps[1].Totals();
  ASSERT_TRUE(before.contains(kLate));
  for (const auto& [id, counts] : before) {
    EXPECT_EQ(after.at(id).first, counts.first) << "transmitter " << id;
    if (id != kLate) {
      EXPECT_EQ(after.at(id).second, counts.second) << "transmitter " << id;
    }
  }
  // About one count per hexagon entered in the first 10 s (~10 m of walk).
  EXPECT_GT(after.at(kLate).second, before.at(kLate).second + 3.0);
  // And in hexagons of the first 10 s, where it had no counter before.
  int gained = 0;
  for (const VisibilityMap::Cell& cell : maps[1].cells()) {
    if (!maps[0].Counter(cell.cell, kLate) && maps[1].Counter(cell.cell, kLate)) ++gained;
  }
  EXPECT_GE(gained, 3);
}

// All 64 bits of the seed count: seeds that agree in their low 32 bits
// still give different runs.
TEST_F(ChannelSlamTest, EveryBitOfTheSeedCounts) {
  const SimulatedRun run = Simulate(13, 3);
  std::set<std::string> maps;
  for (const std::uint64_t seed :
       {std::uint64_t{1}, std::uint64_t{2}, (std::uint64_t{1} << 32) + 1}) {
    ChannelSlamOptions options;
    options.seed = seed;
    ChannelSlam slam(options);
    for (const MeasurementEpoch& m : run.measurements) slam.Process(m);
    maps.insert(ToProto(slam.Maps("agent", 0.1)[1]).SerializeAsString());
  }
  EXPECT_EQ(maps.size(), 3u);
}

// The particles a transmitter first seen gets: one user particle, one
// epoch with one component at a TOA of 30 m, the cloud unthinned.
std::size_t InitialParticles(const ChannelSlamOptions& base) {
  ChannelSlamOptions options = base;
  options.user_particles = 1;
  ChannelSlam slam(options);
  MeasurementEpoch epoch;
  epoch.imu_speed_mps = 1.0;
  epoch.components.push_back({.track_id = 3, .toa_m = 30.0, .aoa_rad = 0.5});
  slam.Process(epoch);
  const std::vector<HybridMap> maps = slam.Maps("agent", 1e-9);
  if (maps.empty() || maps[0].transmitters.size() != 1) return 0;
  return maps[0].transmitters[0].particles.size();
}

// Decision (docs/slam.md, "Initialization"): off by default; with a density
// a far transmitter gets as many particles per metre of its ray as a near
// one, never fewer than transmitter_particles nor more than the maximum.
TEST(ChannelSlamInitializationTest, ATransmittersParticlesFollowItsRayWhenAsked) {
  ChannelSlamOptions options;
  EXPECT_EQ(InitialParticles(options), 100u);
  options.transmitter_particles_per_m = 50.0;
  EXPECT_EQ(InitialParticles(options), 1500u);
  options.transmitter_particles_per_m = 1.0;  // 30 < 100
  EXPECT_EQ(InitialParticles(options), 100u);
  options.transmitter_particles_per_m = 50.0;
  options.max_transmitter_particles = 1000;
  EXPECT_EQ(InitialParticles(options), 1000u);
}

// One user particle walking east at 1 m/s for 5 s, 100 ms epochs, past a
// transmitter 25 m away at 13 degrees to its left (track id 7, clock offset
// 2 m), with the sensors' noise (TOA 0.1 m, AOA 0.035 rad; draws from
// `noise_seed`): in 5 s the bearing turns by about its noise, so the range
// stays open. The transmitter map of the run.
HybridMap WalkPastFarTransmitter(const ChannelSlamOptions& base, std::uint64_t noise_seed) {
  ChannelSlamOptions options = base;
  options.user_particles = 1;  // one transmitter filter
  options.hex_sides_m = {1.0};
  ChannelSlam slam(options);
  const double bearing = 13.0 * std::numbers::pi / 180.0;
  const Eigen::Vector2d at = 25.0 * Eigen::Vector2d(std::cos(bearing), std::sin(bearing));
  std::mt19937_64 rng(noise_seed);
  std::normal_distribution<double> unit;
  for (int k = 0; k <= 50; ++k) {
    const double t = 0.1 * k;
    const Eigen::Vector2d d = at - Eigen::Vector2d(t, 0.0);
    MeasurementEpoch epoch;
    epoch.time_s = t;
    epoch.imu_speed_mps = 1.0;
    epoch.components.push_back({.track_id = 7,
                                .toa_m = d.norm() + 2.0 + 0.1 * unit(rng),
                                .aoa_rad = std::atan2(d.y(), d.x()) + 0.035 * unit(rng)});
    slam.Process(epoch);
  }
  return slam.Maps("agent", 1e-9)[0];
}

// Decision (docs/slam.md, "Regularized resampling"): where the measurements
// leave the range open, resampling alone lets the cloud collapse onto a few
// points of its ray with a small spread that claims a precision no
// measurement gave; regularized resampling keeps it spread along the ray.
TEST(ChannelSlamRegularizationTest, KeepsACloudSpreadWhereTheRangeIsUnobservable) {
  int collapsed = 0;
  for (std::uint64_t seed = 1; seed <= 8; ++seed) {
    ChannelSlamOptions options = testing::SlamDefaultsUntil20261224();
    options.seed = seed;
    const HybridMap plain = WalkPastFarTransmitter(options, seed);
    options = ChannelSlamOptions{};  // regularization 0.5, 100 particles
    options.seed = seed;
    const HybridMap regularized = WalkPastFarTransmitter(options, seed);
    ASSERT_EQ(plain.transmitters.size(), 1u);
    ASSERT_EQ(regularized.transmitters.size(), 1u);
    if (PositionStdDev(plain.transmitters[0]) < 0.75) ++collapsed;
    EXPECT_GT(PositionStdDev(regularized.transmitters[0]), 0.75) << "seed " << seed;
  }
  EXPECT_GE(collapsed, 2);  // 3 of the 8 (0.24-0.66 m)
}

// Decision (docs/slam.md, "Clock offsets below 0"): by default the moves of
// the static model, the roughening and the regularization kernel may take a
// clock offset below 0, where the true offsets of the simulated room are 0;
// nonnegative_clock_offset reflects them at 0, so no estimate is negative.
TEST_F(ChannelSlamTest, NonnegativeClockOffsetKeepsEveryOffsetAtOrAboveZero) {
  const SimulatedRun run = Simulate(10, 5);
  int negative_by_default = 0;
  for (const bool nonnegative : {false, true}) {
    ChannelSlamOptions options;
    options.nonnegative_clock_offset = nonnegative;
    ChannelSlam slam(options);
    for (const MeasurementEpoch& m : run.measurements) slam.Process(m);
    const std::vector<HybridMap> maps = slam.Maps("agent", 0.1);
    ASSERT_FALSE(maps.empty());
    ASSERT_GE(maps[0].transmitters.size(), 5u);
    for (const Transmitter& t : maps[0].transmitters) {
      ASSERT_TRUE(t.clock_offset_m.has_value());
      if (nonnegative) {
        EXPECT_GE(*t.clock_offset_m, 0.0) << "transmitter " << t.id;
      } else if (*t.clock_offset_m < 0.0) {
        ++negative_by_default;
      }
    }
  }
  EXPECT_GE(negative_by_default, 1);
}

TEST(ChannelSlamOptionsTest, EveryRuleNamesTheField) {
  EXPECT_TRUE(ChannelSlamOptions{}.Validate());
  const auto error = [](auto&& change) {
    ChannelSlamOptions o;
    change(o);
    return o.Validate().error();
  };
  EXPECT_THAT(error([](auto& o) { o.user_particles = 0; }),
              HasSubstr("ChannelSlamOptions.user_particles"));
  EXPECT_THAT(error([](auto& o) { o.transmitter_particles = 0; }),
              HasSubstr("transmitter_particles"));
  EXPECT_THAT(error([](auto& o) { o.min_transmitter_particles = 1000; }),
              HasSubstr("min_transmitter_particles: value 1000"));
  EXPECT_THAT(error([](auto& o) { o.transmitter_particles_per_m = -1; }),
              HasSubstr("transmitter_particles_per_m: value -1"));
  EXPECT_THAT(error([](auto& o) {
                o.transmitter_particles_per_m = 10;
                o.max_transmitter_particles = 50;  // below transmitter_particles (100)
              }),
              HasSubstr("max_transmitter_particles: value 50"));
  // Without the density the maximum is not used: more particles than it are fine.
  ChannelSlamOptions many;
  many.transmitter_particles = 3000;
  EXPECT_TRUE(many.Validate());
  EXPECT_THAT(error([](auto& o) { o.toa_std_m = 0; }), HasSubstr("toa_std_m: value 0"));
  EXPECT_THAT(error([](auto& o) { o.heading_std_rad = -1; }), HasSubstr("heading_std_rad"));
  EXPECT_THAT(error([](auto& o) { o.resample_fraction = 1.5; }), HasSubstr("resample_fraction"));
  EXPECT_THAT(error([](auto& o) { o.particles_per_cell = 0; }), HasSubstr("particles_per_cell"));
  EXPECT_THAT(error([](auto& o) { o.regularization = -1; }), HasSubstr("regularization: value -1"));
  EXPECT_THAT(error([](auto& o) { o.hex_sides_m = {}; }), HasSubstr("hex_sides_m"));
  EXPECT_THAT(error([](auto& o) {
                o.hex_sides_m = {1.0, -2.0};
              }),
              HasSubstr("hex_sides_m[1]: value -2"));
}

}  // namespace
}  // namespace fleetmap

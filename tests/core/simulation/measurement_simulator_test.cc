#include "core/simulation/measurement_simulator.h"

#include <cmath>
#include <numbers>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "tests/testing/test_maps.h"

namespace fleetmap {
namespace {

using ::testing::HasSubstr;

class MeasurementSimulatorTest : public ::testing::Test {
 protected:
  void SetUp() override {
    scenario_ = testing::ShippedScenario("symmetric_room");
    scenario_.transmitters[0].clock_offset_m = 3.5;
    geometry_ = std::make_unique<ScenarioGeometry>(scenario_);
  }
  const ScenarioTrack& Track(std::uint32_t id) const {
    for (const auto& t : scenario_.tracks) {
      if (t.id == id) return t;
    }
    return scenario_.tracks.front();
  }
  static SimulationOptions Noiseless() {
    SimulationOptions o;
    o.toa_std_m = o.aoa_std_rad = o.speed_std_mps = o.heading_std_rad = 0.0;
    return o;
  }
  Scenario scenario_;
  std::unique_ptr<ScenarioGeometry> geometry_;
};

TEST_F(MeasurementSimulatorTest, NoiselessMeasurementsFollowEquations223And224) {
  const ScenarioTrack& track = Track(4);  // the centre loop, 24 m
  const SimulatedRun run = SimulateTrack(*geometry_, track, Noiseless());
  ASSERT_EQ(run.measurements.size(), 241u);  // 24 s at 10 Hz, both ends included
  EXPECT_NEAR((run.truth.front().position - track.waypoints.front()).norm(), 0.0, 1e-12);
  EXPECT_NEAR((run.truth.back().position - track.waypoints.back()).norm(), 0.0, 1e-9);
  for (std::size_t k = 0; k < run.measurements.size(); ++k) {
    const MeasurementEpoch& m = run.measurements[k];
    const TruthEpoch& t = run.truth[k];
    EXPECT_DOUBLE_EQ(m.time_s, t.time_s);
    EXPECT_DOUBLE_EQ(m.imu_speed_mps, 1.0);
    EXPECT_DOUBLE_EQ(m.imu_heading_rad, t.heading_rad);
    ASSERT_EQ(m.components.size(), t.visible.size());
    for (const SignalComponent& c : m.components) {
      const SceneTransmitter& tx = geometry_->transmitters()[c.track_id];
      EXPECT_TRUE(geometry_->IsVisible(tx, t.position));
      const Eigen::Vector2d d = tx.position - t.position;
      EXPECT_NEAR(c.toa_m, d.norm() + 3.5, 1e-9);  // clock offset shared by images
      EXPECT_NEAR(std::abs(NormalizeAngle(c.aoa_rad - (std::atan2(d.y(), d.x()) - t.heading_rad))),
                  0.0, 1e-9);
    }
  }
  // Walking at 1 m/s: consecutive epochs are 0.1 m apart.
  EXPECT_NEAR((run.truth[11].position - run.truth[10].position).norm(), 0.1, 1e-9);
}

TEST_F(MeasurementSimulatorTest, EndOffTheGridGetsAFinalEpoch) {
  const ScenarioTrack& track = Track(13);  // 4.243 m: ends between two epochs
  const SimulatedRun run = SimulateTrack(*geometry_, track, Noiseless());
  EXPECT_EQ(run.measurements.size(), 44u);  // t = 0.0 .. 4.2, then 4.243
  EXPECT_NEAR(run.truth.back().time_s, track.LengthM(), 1e-9);
  EXPECT_NEAR((run.truth.back().position - track.waypoints.back()).norm(), 0.0, 1e-9);
}

TEST_F(MeasurementSimulatorTest, SameSeedSameRunOtherSeedOtherRun) {
  SimulationOptions options;
  options.seed = 7;
  const SimulatedRun a = SimulateTrack(*geometry_, Track(10), options);
  const SimulatedRun b = SimulateTrack(*geometry_, Track(10), options);
  options.seed = 8;
  const SimulatedRun c = SimulateTrack(*geometry_, Track(10), options);
  ASSERT_EQ(a.measurements.size(), b.measurements.size());
  bool differs = false;
  for (std::size_t k = 0; k < a.measurements.size(); ++k) {
    ASSERT_EQ(a.measurements[k].components.size(), b.measurements[k].components.size());
    for (std::size_t j = 0; j < a.measurements[k].components.size(); ++j) {
      EXPECT_EQ(a.measurements[k].components[j].toa_m, b.measurements[k].components[j].toa_m);
      differs |= a.measurements[k].components[j].toa_m != c.measurements[k].components[j].toa_m;
    }
  }
  EXPECT_TRUE(differs);
}

TEST_F(MeasurementSimulatorTest, NoiseHasTheConfiguredStandardDeviations) {
  SimulationOptions options;
  options.toa_std_m = 0.3;
  options.aoa_std_rad = 0.05;
  options.speed_std_mps = 0.1;
  options.heading_std_rad = 0.02;
  double toa = 0, aoa = 0, speed = 0, heading = 0;
  int n_components = 0, n_epochs = 0;
  // A distinct seed per track: with one seed every run would draw the same
  // noise sequence and the runs would not be independent samples.
  for (const ScenarioTrack& track : scenario_.tracks) {
    options.seed = 1000 + track.id;
    const SimulatedRun run = SimulateTrack(*geometry_, track, options);
    for (std::size_t k = 0; k < run.measurements.size(); ++k) {
      const auto& m = run.measurements[k];
      const auto& t = run.truth[k];
      speed += std::pow(m.imu_speed_mps - 1.0, 2);
      heading += std::pow(NormalizeAngle(m.imu_heading_rad - t.heading_rad), 2);
      ++n_epochs;
      for (const SignalComponent& c : m.components) {
        const SceneTransmitter& tx = geometry_->transmitters()[c.track_id];
        const Eigen::Vector2d d = tx.position - t.position;
        toa += std::pow(c.toa_m - d.norm() - 3.5, 2);
        aoa += std::pow(NormalizeAngle(c.aoa_rad - std::atan2(d.y(), d.x()) + t.heading_rad), 2);
        ++n_components;
      }
    }
  }
  ASSERT_GT(n_components, 10000);
  EXPECT_NEAR(std::sqrt(toa / n_components), 0.3, 0.01);
  EXPECT_NEAR(std::sqrt(aoa / n_components), 0.05, 0.002);
  EXPECT_NEAR(std::sqrt(speed / n_epochs), 0.1, 0.005);
  EXPECT_NEAR(std::sqrt(heading / n_epochs), 0.02, 0.001);
}

TEST(SimulationOptionsTest, EveryRuleNamesTheField) {
  EXPECT_TRUE(SimulationOptions{}.Validate());
  SimulationOptions o;
  o.epoch_s = 0;
  EXPECT_THAT(o.Validate().error(), HasSubstr("SimulationOptions.epoch_s: value 0"));
  o = {};
  o.toa_std_m = -1;
  EXPECT_THAT(o.Validate().error(), HasSubstr("SimulationOptions.toa_std_m: value -1"));
  o = {};
  o.aoa_std_rad = NAN;
  EXPECT_THAT(o.Validate().error(), HasSubstr("SimulationOptions.aoa_std_rad"));
  o = {};
  o.speed_std_mps = INFINITY;
  EXPECT_THAT(o.Validate().error(), HasSubstr("SimulationOptions.speed_std_mps"));
  o = {};
  o.heading_std_rad = -0.1;
  EXPECT_THAT(o.Validate().error(), HasSubstr("SimulationOptions.heading_std_rad"));
}

}  // namespace
}  // namespace fleetmap

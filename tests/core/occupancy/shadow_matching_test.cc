#include "core/occupancy/shadow_matching.h"

#include <random>

#include <gtest/gtest.h>

#include "core/occupancy/snr_model.h"

namespace fleetmap::occupancy {
namespace {

// A receiver walks north along x = 0, past a 10 m building at x in [5, 20],
// y in [15, 80]. A satellite 45 degrees up in the east is clear before the
// building, then blocked from the street (its ray meets the wall below the
// roof) but would be clear from 4 m or more further west. The fixes are
// biased 6 m to the west, with 2 m of noise.
class ShadowMatchingTest : public ::testing::Test {
 protected:
  void SetUp() override {
    for (int t = 0; t < 60; ++t) {
      const Eigen::Vector3d position(0.0, 1.0 * t, 1.5);
      truth_.push_back(position);
      gnss::GnssEpoch e;
      e.SetUnixTime(1.8e9 + t);
      const Eigen::Vector3d measured =
          position + Eigen::Vector3d(-6.0 + 2.0 * noise_(rng_), 2.0 * noise_(rng_), 0.0);
      const Eigen::Vector3d g = EnuToGeodetic(origin_, measured);
      gnss::GnssFix fix;
      fix.latitude_deg = g.x();
      fix.longitude_deg = g.y();
      fix.altitude_ellipsoid_m = g.z();
      fix.quality = 1;
      e.fix = fix;
      e.hdop = 1.0;
      // East blocked (weak), west and overhead clear (strong).
      for (const auto& [svid, el, az, snr] :
           {std::tuple{1, 45.0, 90.0, t < 15 ? 47.0 : 24.0}, std::tuple{2, 45.0, 270.0, 46.0},
            std::tuple{3, 80.0, 0.0, 47.0}}) {
        gnss::SatelliteInView s;
        s.constellation = gnss::Constellation::kGps;
        s.svid = svid;
        s.elevation_deg = el;
        s.azimuth_deg = az;
        s.snr_dbhz = snr;
        e.satellites.push_back(s);
      }
      epochs_.push_back(e);
    }
  }

  double Error(const ShadowMatchingResult& r) const {
    double sum = 0.0;
    for (std::size_t i = 0; i < r.positions.size(); ++i) {
      sum += (r.positions[i].mean - truth_[r.epoch_of[i]]).head<2>().norm();
    }
    return sum / static_cast<double>(r.positions.size());
  }

  const EnuOrigin origin_{48.0, 11.0, 500.0};
  const VoxelGrid grid_{Eigen::Vector3d(-40.0, -20.0, 0.0), 1.0, 80, 100, 20};
  std::mt19937 rng_{3};
  std::normal_distribution<double> noise_{0.0, 1.0};
  std::vector<gnss::GnssEpoch> epochs_;
  std::vector<Eigen::Vector3d> truth_;
};

// With the building known crisply (free cells 0.001: on a ray of tens of
// cells a free-cell probability of 0.01 already blocks a third of the rays),
// the filter is pulled to the shadow's edge, about 3.5 m west of the truth.
TEST_F(ShadowMatchingTest, TheBuildingsShadowPullsTheBiasedFixesBack) {
  const auto building = [this](std::int64_t cell) {
    const Eigen::Vector3d c = grid_.Center(cell);
    return c.x() >= 5.0 && c.x() <= 20.0 && c.y() >= 15.0 && c.z() < 10.0 ? 0.99 : 0.001;
  };
  ShadowMatchingOptions options;
  options.covariance.uere_m = 4.0;
  const ShadowMatchingResult with_map = ShadowMatch(epochs_, origin_, grid_, building, options);
  const ShadowMatchingResult no_map = ShadowMatch(
      epochs_, origin_, grid_, [](std::int64_t) { return 0.0; }, options);
  ASSERT_EQ(with_map.positions.size(), 60u);
  ASSERT_EQ(no_map.positions.size(), 60u);
  // Without a map the filter follows the biased fixes (about 6 m off); along
  // the building the shadow moves it towards the street.
  const auto along = [&](const ShadowMatchingResult& r) {
    double sum = 0.0;
    for (std::size_t i = 30; i < r.positions.size(); ++i) {
      sum += (r.positions[i].mean - truth_[r.epoch_of[i]]).head<2>().norm();
    }
    return sum / static_cast<double>(r.positions.size() - 30);
  };
  EXPECT_GT(along(no_map), 4.5);
  EXPECT_LT(along(with_map), 0.6 * along(no_map));  // measured: 3.0 m against 6.7 m
  EXPECT_LT(Error(with_map), Error(no_map));
  // Reproducible from the seed.
  const ShadowMatchingResult again = ShadowMatch(epochs_, origin_, grid_, building, options);
  EXPECT_EQ(again.positions.back().mean, with_map.positions.back().mean);
}

// Against no map, the filter follows the fixes' mean path (6 m west of the
// truth) with their noise; the smoother, which also uses the later fixes,
// follows it more closely, with smaller covariances, and ends where the
// filter ends.
TEST_F(ShadowMatchingTest, TheSmootherFollowsTheFixesMeanPathCloserThanTheFilter) {
  ShadowMatchingOptions options;
  options.covariance.uere_m = 2.0;
  const auto no_map = [](std::int64_t) { return 0.0; };
  const ShadowMatchingResult filtered = ShadowMatch(epochs_, origin_, grid_, no_map, options);
  options.smooth = true;
  const ShadowMatchingResult smoothed = ShadowMatch(epochs_, origin_, grid_, no_map, options);
  ASSERT_EQ(smoothed.positions.size(), filtered.positions.size());
  const auto off_mean_path = [&](const ShadowMatchingResult& r) {
    double sum = 0.0;
    for (std::size_t i = 0; i < r.positions.size(); ++i) {
      const Eigen::Vector3d path = truth_[r.epoch_of[i]] + Eigen::Vector3d(-6.0, 0.0, 0.0);
      sum += (r.positions[i].mean - path).head<2>().norm();
    }
    return sum / static_cast<double>(r.positions.size());
  };
  EXPECT_LT(off_mean_path(smoothed),
            0.8 * off_mean_path(filtered));  // measured: 1.24 m against 1.89 m
  for (std::size_t i = 5; i + 5 < smoothed.positions.size(); ++i) {
    const auto trace = [i](const ShadowMatchingResult& r) {
      return r.positions[i].covariance.topLeftCorner(2, 2).trace();
    };
    EXPECT_LT(trace(smoothed), trace(filtered)) << "epoch " << i;
  }
  EXPECT_EQ(smoothed.positions.back().mean, filtered.positions.back().mean);
}

TEST_F(ShadowMatchingTest, EpochsWithoutAFixAreSkipped) {
  epochs_[10].fix.reset();
  const ShadowMatchingResult r =
      ShadowMatch(epochs_, origin_, grid_, [](std::int64_t) { return 0.0; }, {});
  ASSERT_EQ(r.positions.size(), 59u);
  EXPECT_EQ(r.epoch_of[10], 11u);
}

}  // namespace
}  // namespace fleetmap::occupancy

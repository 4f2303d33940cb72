#include "core/occupancy/particles.h"

#include <gtest/gtest.h>

namespace fleetmap::occupancy {
namespace {

TEST(ParticlesTest, SobolPointsAreTheKnownSequence) {
  // The first points of the 2-D Sobol sequence (Joe and Kuo's dimension 2).
  EXPECT_EQ(Sobol2d(1), Eigen::Vector2d(0.5, 0.5));
  EXPECT_EQ(Sobol2d(2), Eigen::Vector2d(0.25, 0.75));
  EXPECT_EQ(Sobol2d(3), Eigen::Vector2d(0.75, 0.25));
  EXPECT_EQ(Sobol2d(4), Eigen::Vector2d(0.125, 0.625));
}

TEST(ParticlesTest, ParticlesFollowTheFixCovariance) {
  Eigen::Matrix2d c;
  c << 9.0, 2.0, 2.0, 4.0;
  const auto p = SobolGaussianParticles(Eigen::Vector3d(10.0, -5.0, 2.0), c, 1023);
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  for (const auto& x : p) {
    mean += x.head<2>();
    EXPECT_EQ(x.z(), 2.0);
  }
  mean /= static_cast<double>(p.size());
  Eigen::Matrix2d cov = Eigen::Matrix2d::Zero();
  for (const auto& x : p) cov += (x.head<2>() - mean) * (x.head<2>() - mean).transpose();
  cov /= static_cast<double>(p.size());
  EXPECT_NEAR(mean.x(), 10.0, 0.02);
  EXPECT_NEAR(mean.y(), -5.0, 0.02);
  EXPECT_NEAR(cov(0, 0), 9.0, 0.3);
  EXPECT_NEAR(cov(0, 1), 2.0, 0.2);
  EXPECT_NEAR(cov(1, 1), 4.0, 0.15);
}

TEST(ParticlesTest, FixCovarianceFromGstAccuracyOrHdop) {
  gnss::GnssEpoch e;
  EXPECT_FALSE(FixCovariance(e, {}).has_value());
  e.fix = gnss::GnssFix{};
  e.fix->hdop = 2.0;
  EXPECT_NEAR((*FixCovariance(e, {5.0}))(0, 0), 50.0, 1e-12);  // (2 * 5 / sqrt 2)^2
  // RTK fixed, RTK float and DGPS fixes have their own UERE.
  for (const auto& [quality, uere] : {std::pair{4, 0.05}, std::pair{5, 0.5}, std::pair{2, 1.0}}) {
    e.fix->quality = quality;
    EXPECT_NEAR((*FixCovariance(e, {}))(0, 0), 2.0 * uere * uere, 1e-12) << quality;
  }
  e.fix->quality = 1;
  e.fix->horizontal_accuracy_m = 4.0;
  EXPECT_NEAR((*FixCovariance(e, {}))(1, 1), std::pow(4.0 / 1.5096, 2), 1e-3);
  e.gst = gnss::NmeaGst{};
  e.gst->sigma_latitude_m = 1.0;
  e.gst->sigma_longitude_m = 3.0;
  const Eigen::Matrix2d c = *FixCovariance(e, {});
  EXPECT_EQ(c(0, 0), 9.0);  // east: longitude
  EXPECT_EQ(c(1, 1), 1.0);
  e.gst->semi_major_m = 2.0;
  e.gst->semi_minor_m = 1.0;
  e.gst->orientation_deg = 90.0;  // the major axis points east
  const Eigen::Matrix2d ellipse = *FixCovariance(e, {});
  EXPECT_NEAR(ellipse(0, 0), 4.0, 1e-12);
  EXPECT_NEAR(ellipse(1, 1), 1.0, 1e-12);
  EXPECT_NEAR(ellipse(0, 1), 0.0, 1e-12);
}

}  // namespace
}  // namespace fleetmap::occupancy

#include "core/occupancy/snr_readings.h"

#include <cmath>

#include <gtest/gtest.h>

namespace fleetmap::occupancy {
namespace {

gnss::SatelliteInView Sat(int svid, double el, double az, std::optional<double> snr) {
  gnss::SatelliteInView s;
  s.constellation = gnss::Constellation::kGps;
  s.svid = s.nmea_id = svid;
  s.elevation_deg = el;
  s.azimuth_deg = az;
  s.snr_dbhz = snr;
  return s;
}

gnss::GnssEpoch Epoch(double t, std::vector<gnss::SatelliteInView> sats) {
  gnss::GnssEpoch e;
  e.time_of_day_s = t;
  e.satellites = std::move(sats);
  return e;
}

TEST(SnrReadingsTest, MaskOmegaHatAndLostSatellites) {
  const std::vector<gnss::GnssEpoch> epochs = {
      Epoch(0.0, {Sat(1, 40.0, 350.0, 40.0), Sat(2, 5.0, 100.0, 45.0)}),
      Epoch(1.0, {Sat(1, 41.0, 355.0, std::nullopt)}),  // listed, no SNR: lost
      Epoch(2.0, {}),                                   // not listed: lost too
      Epoch(3.0, {Sat(1, 43.0, 5.0, 46.0)}),
  };
  const std::vector<SnrReading> r = BuildSnrReadings(epochs, {});
  // Satellite 2 is below the 10 degree mask; satellite 1 four times.
  ASSERT_EQ(r.size(), 4u);
  for (const SnrReading& x : r) EXPECT_EQ(x.svid, 1);
  // Omega_hat is its strongest reading, 46 dB: that reading is the most LOS-like.
  const SnrLikelihood top = EvaluateSnr(46.0, 46.0, SnrModelOptions{});
  EXPECT_DOUBLE_EQ(r[3].f_los, top.los);
  EXPECT_DOUBLE_EQ(r[3].f_nlos, top.nlos);
  EXPECT_DOUBLE_EQ(r[0].f_los, EvaluateSnr(40.0, 46.0, SnrModelOptions{}).los);
  // Lost in the middle: interpolated (the short way round north), 0.1 / 0.9.
  EXPECT_TRUE(r[1].interpolated);
  EXPECT_FALSE(r[1].snr_db.has_value());
  EXPECT_NEAR(r[1].elevation_deg, 41.0, 1e-12);
  EXPECT_NEAR(r[1].azimuth_deg, 355.0, 1e-12);
  EXPECT_NEAR(r[2].azimuth_deg, 0.0, 1e-12);
  EXPECT_EQ(r[2].f_los, 0.1);
  EXPECT_EQ(r[2].f_nlos, 0.9);
  for (const SnrReading& x : r) EXPECT_EQ(x.omega_hat_db, 46.0);
}

TEST(SnrReadingsTest, TheSpreadBelowTheWindowMaximum) {
  // Satellite 1 at 46, 40, 43 dB; satellite 3 at 30 and 30; satellite 1 is
  // lost once (no SNR: not in the spread).
  const std::vector<gnss::GnssEpoch> epochs = {
      Epoch(0.0, {Sat(1, 40.0, 10.0, 46.0), Sat(3, 20.0, 200.0, 30.0)}),
      Epoch(1.0, {Sat(1, 40.0, 10.0, 40.0), Sat(3, 20.0, 200.0, 30.0)}),
      Epoch(2.0, {Sat(3, 20.0, 200.0, 31.0)}),
      Epoch(3.0, {Sat(1, 40.0, 10.0, 43.0)}),
  };
  const SnrSpread spread = MeasureSnrSpread(BuildSnrReadings(epochs, {}));
  ASSERT_EQ(spread.readings(), 6u);
  EXPECT_EQ(spread.below, (std::vector<double>{-6.0, -3.0, -1.0, -1.0, 0.0, 0.0}));
  EXPECT_DOUBLE_EQ(spread.Quantile(0.0), -6.0);
  EXPECT_DOUBLE_EQ(spread.Quantile(1.0), 0.0);
  EXPECT_DOUBLE_EQ(spread.Quantile(0.5), -1.0);
  EXPECT_DOUBLE_EQ(spread.Quantile(0.1), -4.5);  // halfway between -6 and -3
  EXPECT_DOUBLE_EQ(spread.ShareAtLeast(-1.0), 4.0 / 6.0);
  EXPECT_DOUBLE_EQ(spread.ShareAtLeast(-10.0), 1.0);
  EXPECT_DOUBLE_EQ(spread.ShareAtLeast(0.5), 0.0);
  EXPECT_TRUE(std::isnan(MeasureSnrSpread({}).Quantile(0.5)));
}

TEST(SnrReadingsTest, WindowsAndSignalsOfOneSatellite) {
  gnss::SatelliteInView l5 = Sat(1, 40.0, 10.0, 30.0);
  l5.signal_id = 8;
  const std::vector<gnss::GnssEpoch> epochs = {
      Epoch(0.0, {Sat(1, 40.0, 10.0, 35.0), l5}),  // the strongest signal is the reading
      Epoch(5.0, {}), Epoch(20.0, {Sat(1, 42.0, 12.0, 30.0)}),  // another window: no loss across it
  };
  SnrReadingOptions options;
  options.window_s = 10.0;
  const std::vector<SnrReading> r = BuildSnrReadings(epochs, options);
  ASSERT_EQ(r.size(), 2u);
  EXPECT_EQ(*r[0].snr_db, 35.0);
  // Each window has its own Omega_hat: here the reading itself.
  EXPECT_DOUBLE_EQ(r[1].f_los, EvaluateSnr(30.0, 30.0, SnrModelOptions{}).los);
}

}  // namespace
}  // namespace fleetmap::occupancy

#include "core/gnss/gnss_logger.h"

#include <fstream>
#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace fleetmap::gnss {
namespace {

TEST(GnssLoggerTest, StatusCallbacksBecomeEpochsWithTheFixOfTheLastSecond) {
  GnssLoggerDecoder d;
  for (const char* line : {
           "# Fix,Provider,LatitudeDegrees,LongitudeDegrees,AltitudeMeters,SpeedMps,"
           "AccuracyMeters,BearingDegrees,UnixTimeMillis",
           "# Status,UnixTimeMillis,SignalCount,SignalIndex,ConstellationType,Svid,"
           "CarrierFrequencyHz,Cn0DbHz,AzimuthDegrees,ElevationDegrees,UsedInFix,"
           "HasAlmanacData,HasEphemerisData,BasebandCn0DbHz",
           "Fix,GPS,37.5,-122.25,10.5,0.0,4.2,,1699400582000",
           "Fix,FLP,37.6,-122.26,10.5,0.0,3.0,,1699400582100",
           "Status,1699400582500,3,0,1,7,1575420000,41.5,123.0,45.0,1,1,1,38.0",
           "Status,1699400582500,3,1,6,12,1575420000,35.0,300.5,12.25,1,1,1,33.0",
           "Status,1699400582500,3,2,9,3,1575420000,20.0,10.0,5.0,0,0,0,18.0",
           "Raw,1699400582500,123",
           "Fix,GPS,37.7,-122.27,,0.0,,,1699400590000",
           "Status,1699400591000,1,0,x,7,1575420000,41.5,123.0,45.0,1,1,1,38.0",
       }) {
    d.AddLine(line);
  }
  d.Finish();
  const std::vector<GnssEpoch> epochs = d.TakeEpochs();
  ASSERT_EQ(epochs.size(), 2u);
  const GnssEpoch& e = epochs[0];
  EXPECT_EQ(e.TimeString(), "2023-11-07T23:43:02.500Z");
  ASSERT_TRUE(e.fix.has_value());
  EXPECT_EQ(e.fix->latitude_deg, 37.5);  // the GPS fix, not the fused one
  EXPECT_EQ(e.fix->altitude_ellipsoid_m, 10.5);
  EXPECT_EQ(e.fix->horizontal_accuracy_m, 4.2);
  ASSERT_EQ(e.satellites.size(), 3u);
  EXPECT_EQ(e.satellites[0].constellation, Constellation::kGps);
  EXPECT_EQ(e.satellites[0].svid, 7);
  EXPECT_EQ(e.satellites[0].snr_dbhz, 41.5);
  EXPECT_EQ(e.satellites[0].azimuth_deg, 123.0);
  EXPECT_EQ(e.satellites[0].elevation_deg, 45.0);
  EXPECT_EQ(e.satellites[0].carrier_frequency_hz, 1575420000.0);
  EXPECT_EQ(e.satellites[1].constellation, Constellation::kGalileo);
  EXPECT_EQ(e.satellites[2].constellation, Constellation::kUnknown);
  // The last fix had no callback after it: an epoch of its own.
  EXPECT_TRUE(epochs[1].satellites.empty());
  EXPECT_EQ(epochs[1].fix->latitude_deg, 37.7);
  EXPECT_FALSE(epochs[1].fix->horizontal_accuracy_m.has_value());
  EXPECT_EQ(d.stats().fix_rows, 2);
  EXPECT_EQ(d.stats().status_rows, 3);
  EXPECT_EQ(d.stats().other_rows, 2);  // the FLP fix and the Raw row
  EXPECT_EQ(d.stats().malformed, 1);
}

// Real logs of ../shared/gnss-data (FORMAT.md 4): a Pixel 7 with the current
// column names and a 2016 log with the old ones.
TEST(GnssLoggerTest, ReadsTheFixesOfRealLogs) {
  const auto decode = [](const std::string& path) {
    std::ifstream in(path);
    EXPECT_TRUE(in) << path;
    GnssLoggerDecoder d;
    std::string line;
    while (std::getline(in, line)) d.AddLine(line);
    d.Finish();
    return std::pair(d.TakeEpochs(), d.stats());
  };
  const auto [pixel, pixel_stats] = decode(FLEETMAP_GNSS_DATA_DIR "/gnss_lib_py/pixel6.txt");
  EXPECT_EQ(pixel.size(), 94u);  // its GPS fixes; FLP and NLP are skipped
  EXPECT_EQ(pixel_stats.malformed, 0);
  EXPECT_EQ(pixel.front().TimeString(), "2023-11-07T23:43:02.000Z");
  EXPECT_NEAR(pixel.front().fix->latitude_deg, 37.4265079783, 1e-10);
  EXPECT_NEAR(*pixel.front().fix->horizontal_accuracy_m, 4.2366138, 1e-7);
  const auto [old, old_stats] = decode(FLEETMAP_GNSS_DATA_DIR
                                       "/gps-measurement-tools/"
                                       "pseudoranges_log_2016_06_30_21_26_07.txt");
  ASSERT_FALSE(old.empty());
  EXPECT_EQ(old_stats.malformed, 0);
  EXPECT_NEAR(old.front().fix->latitude_deg, 37.422541, 1e-9);
  EXPECT_EQ(old.front().fix->horizontal_accuracy_m, 3.0);
  EXPECT_EQ(old.front().TimeString(), "2016-06-30T21:26:09.000Z");
}

TEST(GnssLoggerTest, TellsGnssLoggerLogsFromNmea) {
  EXPECT_TRUE(LooksLikeGnssLogger("# Header Description:\n# \n"));
  EXPECT_TRUE(LooksLikeGnssLogger("Fix,GPS,37.5,-122.25"));
  EXPECT_FALSE(LooksLikeGnssLogger("$GPGGA,101500.00,5230.0000,N,01322.5000,E,1\n$GPGSV"));
  EXPECT_FALSE(LooksLikeGnssLogger("# Name: BU-353S4\n$GPGGA,1"));
}

}  // namespace
}  // namespace fleetmap::gnss

#include "core/gnss/nmea.h"

#include <cstdio>
#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace fleetmap::gnss {
namespace {

// "$" + body + "*" + checksum.
std::string Sentence(const std::string& body) {
  unsigned sum = 0;
  for (const char c : body) sum ^= static_cast<unsigned char>(c);
  char tail[8];
  std::snprintf(tail, sizeof tail, "*%02X", sum);
  return "$" + body + tail;
}

TEST(NmeaDecoderTest, DecodesAnEpochOfGgaRmcGsaGstAndGsv) {
  NmeaDecoder d;
  d.AddLine(Sentence("GNRMC,003956.00,A,4552.65403,S,17030.00668,E,0.025,,120419,,,A,V") + "\r\n");
  d.AddLine(Sentence("GNGGA,003956.00,4552.65403,S,17030.00668,E,1,12,0.64,14.2,M,1.8,M,,"));
  d.AddLine(Sentence("GNGSA,A,3,13,16,21,15,10,29,27,20,,,,,1.05,0.64,0.83,1"));
  d.AddLine(Sentence("GPGSV,2,1,05,05,06,110,19,10,24,284,34,13,37,124,29,15,63,083,11,1"));
  d.AddLine(Sentence("GPGSV,2,2,05,16,11,248,,1"));
  d.AddLine(Sentence("GLGSV,1,1,01,82,45,360,40,1"));
  d.AddLine(Sentence("GNGST,003956.00,12.0,1.5,0.8,45.0,1.1,0.9,2.5"));
  d.AddLine(Sentence("GNRMC,003957.00,A,4552.65403,S,17030.00668,E,0.025,,120419,,,A,V"));
  d.Finish();
  const std::vector<GnssEpoch> epochs = d.TakeEpochs();
  ASSERT_EQ(epochs.size(), 2u);
  const GnssEpoch& e = epochs[0];
  EXPECT_EQ(e.TimeString(), "2019-04-12T00:39:56.000Z");
  EXPECT_EQ(e.UnixTime(), 1555029596.0);  // date -u -d 2019-04-12T00:39:56Z +%s
  ASSERT_TRUE(e.fix.has_value());
  EXPECT_NEAR(e.fix->latitude_deg, -(45.0 + 52.65403 / 60.0), 1e-12);
  EXPECT_NEAR(e.fix->longitude_deg, 170.0 + 30.00668 / 60.0, 1e-12);
  EXPECT_EQ(e.fix->quality, 1);
  EXPECT_EQ(e.fix->altitude_msl_m, 14.2);
  EXPECT_EQ(e.fix->geoid_separation_m, 1.8);
  EXPECT_EQ(e.pdop, 1.05);
  EXPECT_EQ(e.vdop, 0.83);
  ASSERT_TRUE(e.gst.has_value());
  EXPECT_EQ(e.gst->sigma_latitude_m, 1.1);
  EXPECT_EQ(e.gst->sigma_altitude_m, 2.5);
  // Both talkers' GSV form one list, in sentence order.
  ASSERT_EQ(e.satellites.size(), 6u);
  EXPECT_EQ(e.satellites[0].constellation, Constellation::kGps);
  EXPECT_EQ(e.satellites[0].svid, 5);
  EXPECT_EQ(e.satellites[0].elevation_deg, 6.0);
  EXPECT_EQ(e.satellites[0].azimuth_deg, 110.0);
  EXPECT_EQ(e.satellites[0].snr_dbhz, 19.0);
  EXPECT_EQ(e.satellites[0].signal_id, 1);
  EXPECT_FALSE(e.satellites[4].snr_dbhz.has_value());  // empty SNR: not 0
  EXPECT_EQ(e.satellites[5].constellation, Constellation::kGlonass);
  EXPECT_EQ(e.satellites[5].svid, 18);
  EXPECT_EQ(e.satellites[5].azimuth_deg, 0.0);  // 360 is north
  EXPECT_TRUE(epochs[1].satellites.empty());
}

TEST(NmeaDecoderTest, BadChecksumsAndNoiseAreCountedNotFatal) {
  NmeaDecoder d;
  std::string good = Sentence("GPGGA,120000.00,4807.038,N,01131.000,E,1,08,0.9,545.4,M,46.9,M,,");
  std::string bad = good;
  bad[10] = '9';  // the checksum no longer matches
  d.AddLine("# Date: 2020-01-02");
  d.AddLine(bad);
  d.AddLine("\x01\x02garbage");
  d.AddLine("");
  d.AddLine("$GPGGA,120000.00,4807.038,N,01131.000,E,1,08,0.9,545.4,M,46.9,M,,*ZZ");
  d.AddLine(Sentence("GPGGA,120001.00,48x7.038,N,01131.000,E,1,08,0.9,545.4,M,46.9,M,,"));
  d.AddLine(good);
  d.Finish();
  EXPECT_EQ(d.stats().lines, 7);
  EXPECT_EQ(d.stats().bad_checksum, 2);
  EXPECT_EQ(d.stats().malformed, 1);
  EXPECT_EQ(d.stats().sentences, 2);
  const auto epochs = d.TakeEpochs();
  ASSERT_EQ(epochs.size(), 1u);
  // GGA carries no date: the log's "# Date:" comment gives it, as in gpsd.
  EXPECT_EQ(epochs[0].TimeString(), "2020-01-02T12:00:00.000Z");
  EXPECT_NEAR(epochs[0].fix->latitude_deg, 48.0 + 7.038 / 60.0, 1e-12);
}

TEST(NmeaDecoderTest, GsvRunsFollowGpsdsBoundaryRules) {
  NmeaDecoder d;
  d.AddLine(Sentence("GPGSV,1,1,02,01,10,100,30,02,20,200,40"));
  EXPECT_EQ(d.gsv_list().size(), 2u);
  // A second part 1 inside the same run does not clear the list.
  d.AddLine(Sentence("GPGSV,1,1,01,03,30,300,35"));
  EXPECT_EQ(d.gsv_list().size(), 3u);
  // After another sentence, part 1 starts a new list.
  d.AddLine(Sentence("GPGSA,A,3,01,02,,,,,,,,,,,2.0,1.0,1.5"));
  d.AddLine(Sentence("GPGSV,1,1,01,04,40,010,45"));
  ASSERT_EQ(d.gsv_list().size(), 1u);
  EXPECT_EQ(d.gsv_list()[0].svid, 4);
  // Blocks with no id or id 0 are skipped; el/az need each other.
  d.AddLine(Sentence("GPGSA,A,3,,,,,,,,,,,,,2.0,1.0,1.5"));
  d.AddLine(Sentence("GPGSV,1,1,03,,10,100,30,00,20,200,40,05,,120,33"));
  ASSERT_EQ(d.gsv_list().size(), 1u);
  EXPECT_FALSE(d.gsv_list()[0].elevation_deg.has_value());
  EXPECT_FALSE(d.gsv_list()[0].azimuth_deg.has_value());
  EXPECT_EQ(d.gsv_list()[0].snr_dbhz, 33.0);
  // A malformed GSV (part beyond the total) clears the list.
  d.AddLine(Sentence("GPGSV,1,2,03,06,10,100,30"));
  EXPECT_TRUE(d.gsv_list().empty());
  EXPECT_EQ(d.stats().malformed, 1);
}

TEST(NmeaIdentityTest, MapsEveryTalkersIdRanges) {
  EXPECT_EQ(SatelliteIdentity("GP", 7, 0), std::pair(Constellation::kGps, 7));
  EXPECT_EQ(SatelliteIdentity("GP", 46, 0), std::pair(Constellation::kSbas, 133));
  EXPECT_EQ(SatelliteIdentity("GP", 70, 0), std::pair(Constellation::kGlonass, 6));
  EXPECT_EQ(SatelliteIdentity("GP", 195, 0), std::pair(Constellation::kQzss, 3));
  EXPECT_EQ(SatelliteIdentity("GP", 100, 0), std::pair(Constellation::kUnknown, 0));
  EXPECT_EQ(SatelliteIdentity("GA", 12, 0), std::pair(Constellation::kGalileo, 12));
  EXPECT_EQ(SatelliteIdentity("GA", 312, 0), std::pair(Constellation::kGalileo, 12));
  EXPECT_EQ(SatelliteIdentity("GB", 215, 0), std::pair(Constellation::kBeidou, 15));
  EXPECT_EQ(SatelliteIdentity("PQ", 15, 4), std::pair(Constellation::kBeidou, 15));
  EXPECT_EQ(SatelliteIdentity("QZ", 2, 0), std::pair(Constellation::kQzss, 2));
}

}  // namespace
}  // namespace fleetmap::gnss

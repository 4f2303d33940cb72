// gpsd as the oracle of the NMEA decoder (../shared/gnss-data/FORMAT.md,
// strategy A): every sentence gpsd echoed in a .chk file is fed to the
// decoder in order, and at every SKY report with satellites the decoder's
// accumulated GSV list must equal gpsd's: the same satellites (gnssid, svid)
// in the same order with the same elevation, azimuth and SNR, present or
// absent alike. Runs over every .chk in the folder.
#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "core/gnss/nmea.h"

namespace fleetmap::gnss {
namespace {

const std::filesystem::path kGpsdDir = FLEETMAP_GNSS_DATA_DIR "/gpsd";

struct Expected {
  int gnssid = 0, svid = 0;
  std::optional<double> el, az, ss;
};

std::string Describe(const std::optional<double>& v) {
  return v ? std::to_string(static_cast<int>(*v)) : "-";
}

// What gpsd prints of a satellite list: json_sky_dump loops over the first
// `reported` slots (the number of satellites with a PRN) and skips PRN 0, so
// every slot without a PRN also drops one entry at the end (FORMAT.md 2.2).
std::vector<const SatelliteInView*> AsGpsdPrints(const std::vector<SatelliteInView>& list) {
  const auto reported = static_cast<std::size_t>(std::count_if(
      list.begin(), list.end(),
      [](const SatelliteInView& s) { return s.constellation != Constellation::kUnknown; }));
  std::vector<const SatelliteInView*> out;
  for (std::size_t i = 0; i < reported && i < list.size(); ++i) {
    if (list[i].constellation != Constellation::kUnknown) out.push_back(&list[i]);
  }
  return out;
}

// Empty when equal, else the first difference.
std::string Compare(const std::vector<const SatelliteInView*>& ours,
                    const std::vector<Expected>& theirs) {
  if (ours.size() != theirs.size()) {
    return "decoder lists " + std::to_string(ours.size()) + " satellites, gpsd " +
           std::to_string(theirs.size());
  }
  for (std::size_t i = 0; i < ours.size(); ++i) {
    const SatelliteInView& a = *ours[i];
    const Expected& b = theirs[i];
    const bool same = static_cast<int>(a.constellation) == b.gnssid && a.svid == b.svid &&
                      a.elevation_deg == b.el && a.azimuth_deg == b.az && a.snr_dbhz == b.ss;
    if (!same) {
      return "satellite " + std::to_string(i) + ": decoder " + a.talker + " id " +
             std::to_string(a.nmea_id) + " -> gnssid " +
             std::to_string(static_cast<int>(a.constellation)) + " svid " + std::to_string(a.svid) +
             " el " + Describe(a.elevation_deg) + " az " + Describe(a.azimuth_deg) + " ss " +
             Describe(a.snr_dbhz) + "; gpsd gnssid " + std::to_string(b.gnssid) + " svid " +
             std::to_string(b.svid) + " el " + Describe(b.el) + " az " + Describe(b.az) + " ss " +
             Describe(b.ss);
    }
  }
  return "";
}

std::optional<double> Optional(const nlohmann::json& j, const char* key) {
  if (!j.contains(key)) return std::nullopt;
  return j[key].get<double>();
}

TEST(NmeaGpsdOracleTest, SatelliteListsEqualGpsdsInEveryLog) {
  ASSERT_TRUE(std::filesystem::is_directory(kGpsdDir))
      << kGpsdDir << " is missing: the gpsd logs come with the project's shared data";
  std::vector<std::filesystem::path> files;
  for (const auto& entry : std::filesystem::directory_iterator(kGpsdDir)) {
    if (entry.path().string().ends_with(".log.chk")) files.push_back(entry.path());
  }
  std::sort(files.begin(), files.end());
  ASSERT_GE(files.size(), 50u);
  int total_reports = 0, total_satellites = 0;
  for (const auto& path : files) {
    std::ifstream in(path);
    NmeaDecoder decoder;
    std::string line;
    int reports = 0, line_number = 0;
    while (std::getline(in, line)) {
      ++line_number;
      if (line.starts_with("$")) {
        decoder.AddLine(line);
        continue;
      }
      if (!line.starts_with("{\"class\":\"SKY\"") ||
          line.find("\"satellites\"") == std::string::npos) {
        continue;
      }
      const nlohmann::json sky = nlohmann::json::parse(line);
      std::vector<Expected> expected;
      for (const auto& s : sky["satellites"]) {
        expected.push_back({s["gnssid"].get<int>(), s["svid"].get<int>(), Optional(s, "el"),
                            Optional(s, "az"), Optional(s, "ss")});
      }
      const std::string diff = Compare(AsGpsdPrints(decoder.gsv_list()), expected);
      EXPECT_EQ(diff, "") << path.filename().string() << ":" << line_number;
      ++reports;
      total_satellites += static_cast<int>(expected.size());
    }
    EXPECT_GT(reports, 0) << path.filename().string() << " has no SKY report with satellites";
    EXPECT_EQ(decoder.stats().bad_checksum, 0)
        << path.filename().string() << ": gpsd echoed only sentences it accepted";
    total_reports += reports;
  }
  // FORMAT.md: 1616 SKY reports in the copied set.
  EXPECT_EQ(total_reports, 1616);
  RecordProperty("sky_reports", total_reports);
  RecordProperty("satellites", total_satellites);
}

// The GST reports: each equals the decoder's reading of the GST sentence
// before it (gpsd prints %.3f), and the positions: the decoder's GGA fix of an
// epoch equals gpsd's last TPV of the same time of day (FORMAT.md 2.3, 2.4).
TEST(NmeaGpsdOracleTest, GstAndGgaPositionsEqualGpsdsInEveryLog) {
  ASSERT_TRUE(std::filesystem::is_directory(kGpsdDir)) << kGpsdDir << " is missing";
  int gst_reports = 0, positions = 0;
  for (const auto& entry : std::filesystem::directory_iterator(kGpsdDir)) {
    if (!entry.path().string().ends_with(".log.chk")) continue;
    const std::string name = entry.path().filename().string();
    std::ifstream in(entry.path());
    NmeaDecoder decoder;
    std::optional<NmeaGst> pending_gst;
    std::map<std::string, std::pair<double, double>> tpv;  // time of day -> last lat, lon
    std::string line;
    while (std::getline(in, line)) {
      if (line.starts_with("$")) {
        decoder.AddLine(line);
        if (line.size() > 6 && line.substr(3, 3) == "GST") {
          NmeaDecoder one;
          one.AddLine(line);
          one.Finish();
          const auto epochs = one.TakeEpochs();
          pending_gst = epochs.empty() ? std::nullopt : epochs[0].gst;
        }
        continue;
      }
      if (!line.starts_with("{\"class\":\"GST\"") && !line.starts_with("{\"class\":\"TPV\"")) {
        continue;
      }
      const nlohmann::json j = nlohmann::json::parse(line);
      if (j["class"] == "GST") {
        if (!pending_gst) continue;  // a repeated report
        const auto near = [&](const char* key, const std::optional<double>& ours) {
          EXPECT_EQ(j.contains(key), ours.has_value()) << name << " GST " << key;
          if (j.contains(key) && ours) {
            EXPECT_NEAR(j[key].get<double>(), *ours, 5e-4) << name << " GST " << key;
          }
        };
        near("rms", pending_gst->rms_m);
        near("major", pending_gst->semi_major_m);
        near("minor", pending_gst->semi_minor_m);
        near("orient", pending_gst->orientation_deg);
        near("lat", pending_gst->sigma_latitude_m);
        near("lon", pending_gst->sigma_longitude_m);
        near("alt", pending_gst->sigma_altitude_m);
        pending_gst.reset();
        ++gst_reports;
      } else if (j.contains("time") && j.contains("lat") && j.contains("lon")) {
        const std::string time = j["time"];
        tpv[time.substr(time.find('T') + 1)] = {j["lat"].get<double>(), j["lon"].get<double>()};
      }
    }
    decoder.Finish();
    for (const GnssEpoch& e : decoder.TakeEpochs()) {
      // GGA fixes only (RMC's carry no altitude): the pairing FORMAT.md checked.
      if (!e.fix || !e.fix->altitude_msl_m) continue;
      const std::string time = e.TimeString();
      const auto it = tpv.find(time.substr(time.find('T') + 1));
      if (it == tpv.end()) continue;
      EXPECT_NEAR(e.fix->latitude_deg, it->second.first, 1e-8) << name << " " << time;
      EXPECT_NEAR(e.fix->longitude_deg, it->second.second, 1e-8) << name << " " << time;
      ++positions;
    }
  }
  // FORMAT.md: 243 GST sentences answered with a report, 1124 pairable GGA.
  EXPECT_EQ(gst_reports, 243);
  EXPECT_GE(positions, 1100);
  RecordProperty("positions", positions);
}

}  // namespace
}  // namespace fleetmap::gnss

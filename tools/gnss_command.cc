// fleetmap gnss decode LOG: the epochs of an NMEA 0183 log as JSON lines
// (docs/gnss.md), so that users can check what was read.
#include <fstream>
#include <iostream>
#include <memory>
#include <string>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "core/gnss/nmea.h"
#include "tools/commands.h"

namespace fleetmap::tools {
namespace {

using gnss::GnssEpoch;

template <typename T>
void Put(nlohmann::json& j, const char* key, const std::optional<T>& v) {
  if (v) j[key] = *v;
}

nlohmann::json EpochJson(const GnssEpoch& e) {
  nlohmann::json j;
  if (const std::string t = e.TimeString(); !t.empty()) j["time"] = t;
  Put(j, "unix_time_s", e.UnixTime());
  if (e.fix) {
    nlohmann::json fix;
    fix["latitude_deg"] = e.fix->latitude_deg;
    fix["longitude_deg"] = e.fix->longitude_deg;
    Put(fix, "altitude_msl_m", e.fix->altitude_msl_m);
    Put(fix, "geoid_separation_m", e.fix->geoid_separation_m);
    fix["quality"] = e.fix->quality;
    Put(fix, "satellites_used", e.fix->satellites_used);
    Put(fix, "horizontal_accuracy_m", e.fix->horizontal_accuracy_m);
    j["fix"] = fix;
  }
  nlohmann::json uncertainty = nlohmann::json::object();
  Put(uncertainty, "hdop", e.hdop);
  Put(uncertainty, "pdop", e.pdop);
  Put(uncertainty, "vdop", e.vdop);
  if (e.gst) {
    nlohmann::json gst = nlohmann::json::object();
    Put(gst, "rms_m", e.gst->rms_m);
    Put(gst, "semi_major_m", e.gst->semi_major_m);
    Put(gst, "semi_minor_m", e.gst->semi_minor_m);
    Put(gst, "orientation_deg", e.gst->orientation_deg);
    Put(gst, "sigma_latitude_m", e.gst->sigma_latitude_m);
    Put(gst, "sigma_longitude_m", e.gst->sigma_longitude_m);
    Put(gst, "sigma_altitude_m", e.gst->sigma_altitude_m);
    uncertainty["gst"] = gst;
  }
  if (!uncertainty.empty()) j["uncertainty"] = uncertainty;
  nlohmann::json sats = nlohmann::json::array();
  for (const gnss::SatelliteInView& s : e.satellites) {
    nlohmann::json o;
    o["constellation"] = gnss::ConstellationName(s.constellation);
    o["svid"] = s.svid;
    o["talker"] = s.talker;
    o["nmea_id"] = s.nmea_id;
    if (s.signal_id != 0) o["signal_id"] = s.signal_id;
    Put(o, "elevation_deg", s.elevation_deg);
    Put(o, "azimuth_deg", s.azimuth_deg);
    Put(o, "snr_dbhz", s.snr_dbhz);
    sats.push_back(o);
  }
  j["satellites"] = sats;
  return j;
}

}  // namespace

void RegisterGnssCommand(CLI::App& app, int& exit_code) {
  CLI::App* gnss = app.add_subcommand("gnss", "GNSS logs (docs/gnss.md).");
  gnss->require_subcommand(1);
  struct Args {
    std::string path;
  };
  auto args = std::make_shared<Args>();
  CLI::App* decode = gnss->add_subcommand(
      "decode",
      "Decode an NMEA 0183 log and print its epochs as JSON lines (time, fix and its "
      "uncertainty, satellites with constellation, id, elevation, azimuth, SNR); a summary "
      "with the number of bad checksums goes to stderr.");
  decode->add_option("LOG", args->path, "NMEA 0183 log (one sentence per line)")->required();
  decode->callback([args, &exit_code] {
    std::ifstream in(args->path, std::ios::binary);
    if (!in) {
      std::cerr << "fleetmap gnss decode: " << args->path << ": cannot open\n";
      exit_code = 1;
      return;
    }
    gnss::NmeaDecoder decoder;
    std::int64_t epochs = 0;
    const auto flush = [&] {
      for (const GnssEpoch& e : decoder.TakeEpochs()) {
        std::cout << EpochJson(e).dump() << "\n";
        ++epochs;
      }
    };
    std::string line;
    while (std::getline(in, line)) {
      decoder.AddLine(line);
      flush();
    }
    if (in.bad()) {
      std::cerr << "fleetmap gnss decode: " << args->path << ": read error\n";
      exit_code = 1;
      return;
    }
    decoder.Finish();
    flush();
    const gnss::NmeaStats& s = decoder.stats();
    std::cerr << fmt::format(
        "{}: {} lines, {} sentences, {} epochs; skipped: {} bad checksums, {} malformed, {} "
        "other lines\n",
        args->path, s.lines, s.sentences, epochs, s.bad_checksum, s.malformed, s.ignored);
    exit_code = 0;
  });
}

}  // namespace fleetmap::tools

// fleetmap gnss decode LOG: the epochs of an NMEA 0183 log as JSON lines
// (docs/gnss.md), so that users can check what was read.
#include <fstream>
#include <iostream>
#include <memory>
#include <string>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "core/gnss/gnss_logger.h"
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
    Put(fix, "altitude_ellipsoid_m", e.fix->altitude_ellipsoid_m);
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
    Put(o, "carrier_frequency_hz", s.carrier_frequency_hz);
    sats.push_back(o);
  }
  j["satellites"] = sats;
  return j;
}

// Feeds every line to the decoder (NmeaDecoder or GnssLoggerDecoder) and
// prints the epochs as they complete; false on a read error.
template <typename Decoder>
bool DecodeLines(std::istream& in, Decoder& decoder, std::int64_t& epochs) {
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
  if (in.bad()) return false;
  decoder.Finish();
  flush();
  return true;
}

}  // namespace

void RegisterGnssCommand(CLI::App& app, int& exit_code) {
  CLI::App* gnss = app.add_subcommand("gnss", "GNSS logs (docs/gnss.md).");
  gnss->require_subcommand(1);
  struct Args {
    std::string path;
    std::string format = "auto";
    std::string provider = "GPS";
  };
  auto args = std::make_shared<Args>();
  CLI::App* decode = gnss->add_subcommand(
      "decode",
      "Decode an NMEA 0183 or Android GnssLogger log and print its epochs as JSON lines (time, "
      "fix and its uncertainty, satellites with constellation, id, elevation, azimuth, SNR); a "
      "summary with the lines skipped (bad checksums, malformed rows) goes to stderr.");
  decode->add_option("LOG", args->path, "NMEA 0183 log or GnssLogger .txt")->required();
  decode->add_option("--format", args->format, "auto (from the first lines), nmea, gnsslogger")
      ->check(CLI::IsMember({"auto", "nmea", "gnsslogger"}))
      ->capture_default_str();
  decode->add_option("--provider", args->provider, "GnssLogger: the Fix rows used")
      ->capture_default_str();
  decode->callback([args, &exit_code] {
    std::ifstream in(args->path, std::ios::binary);
    if (!in) {
      std::cerr << "fleetmap gnss decode: " << args->path << ": cannot open\n";
      exit_code = 1;
      return;
    }
    std::string format = args->format;
    if (format == "auto") {
      std::string head(4096, '\0');
      in.read(head.data(), static_cast<std::streamsize>(head.size()));
      head.resize(static_cast<std::size_t>(in.gcount()));
      format = gnss::LooksLikeGnssLogger(head) ? "gnsslogger" : "nmea";
      in.clear();
      in.seekg(0);
    }
    std::int64_t epochs = 0;
    bool read = false;
    std::string summary;
    if (format == "nmea") {
      gnss::NmeaDecoder nmea;
      read = DecodeLines(in, nmea, epochs);
      const gnss::NmeaStats& s = nmea.stats();
      summary = fmt::format(
          "{}: NMEA, {} lines, {} sentences, {} epochs; skipped: {} bad checksums, {} "
          "malformed, {} other lines\n",
          args->path, s.lines, s.sentences, epochs, s.bad_checksum, s.malformed, s.ignored);
    } else {
      gnss::GnssLoggerDecoder logger(args->provider);
      read = DecodeLines(in, logger, epochs);
      const gnss::GnssLoggerStats& s = logger.stats();
      summary = fmt::format(
          "{}: GnssLogger, {} lines, {} {} fixes, {} status rows, {} epochs; skipped: {} "
          "malformed rows, {} other rows, {} comments and empty lines\n",
          args->path, s.lines, s.fix_rows, args->provider, s.status_rows, epochs, s.malformed,
          s.other_rows, s.ignored);
    }
    if (!read) {
      std::cerr << "fleetmap gnss decode: " << args->path << ": read error\n";
      exit_code = 1;
      return;
    }
    std::cerr << summary;
    exit_code = 0;
  });
}

}  // namespace fleetmap::tools

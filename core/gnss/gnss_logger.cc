#include "core/gnss/gnss_logger.h"

#include <algorithm>
#include <cmath>
#include <initializer_list>
#include <utility>

#include "core/gnss/text_fields.h"

namespace fleetmap::gnss {
namespace {

using internal::Malformed;
using internal::Number;
using internal::SplitFields;

bool SameText(std::string_view a, std::string_view b) {
  return a.size() == b.size() && std::equal(a.begin(), a.end(), b.begin(), [](char x, char y) {
           return std::tolower(static_cast<unsigned char>(x)) ==
                  std::tolower(static_cast<unsigned char>(y));
         });
}

// Android's documented layouts, for logs without a header line.
const std::map<std::string, std::vector<std::string>, std::less<>>& DefaultColumns() {
  static const auto* columns = new std::map<std::string, std::vector<std::string>, std::less<>>{
      {"Fix",
       {"Fix", "Provider", "LatitudeDegrees", "LongitudeDegrees", "AltitudeMeters", "SpeedMps",
        "AccuracyMeters", "BearingDegrees", "UnixTimeMillis"}},
      {"Status",
       {"Status", "UnixTimeMillis", "SignalCount", "SignalIndex", "ConstellationType", "Svid",
        "CarrierFrequencyHz", "Cn0DbHz", "AzimuthDegrees", "ElevationDegrees"}},
  };
  return *columns;
}

}  // namespace

Constellation AndroidConstellation(int type) {
  switch (type) {
    case 1:
      return Constellation::kGps;
    case 2:
      return Constellation::kSbas;
    case 3:
      return Constellation::kGlonass;
    case 4:
      return Constellation::kQzss;
    case 5:
      return Constellation::kBeidou;
    case 6:
      return Constellation::kGalileo;
    case 7:
      return Constellation::kNavic;
    default:
      return Constellation::kUnknown;
  }
}

bool LooksLikeGnssLogger(std::string_view head) {
  for (const std::string_view marker :
       {"# Header Description", "\nFix,", "\nStatus,", "\nRaw,", "# Fix,", "# Status,", "# Raw,"}) {
    if (head.find(marker) != std::string_view::npos) return true;
  }
  return head.starts_with("Fix,") || head.starts_with("Status,") || head.starts_with("Raw,");
}

GnssLoggerDecoder::GnssLoggerDecoder(std::string provider) : provider_(std::move(provider)) {
  for (const auto& [type, names] : DefaultColumns()) {
    for (std::size_t i = 0; i < names.size(); ++i) columns_[type][names[i]] = i;
  }
}

void GnssLoggerDecoder::AddLine(std::string_view line) {
  ++stats_.lines;
  line = internal::TrimLineEnd(line);
  if (line.empty()) {
    ++stats_.ignored;
    return;
  }
  if (line.front() == '#') {
    ++stats_.ignored;
    // "# Fix,Provider,..." names the columns of the Fix rows.
    std::string_view header = line.substr(1);
    while (!header.empty() && header.front() == ' ') header.remove_prefix(1);
    const std::vector<std::string_view> names = SplitFields(header);
    if (names.size() > 2 && (names[0] == "Fix" || names[0] == "Status")) {
      auto& columns = columns_[std::string(names[0])];
      columns.clear();
      for (std::size_t i = 0; i < names.size(); ++i) columns[std::string(names[i])] = i;
    }
    return;
  }
  const std::vector<std::string_view> fields = SplitFields(line);
  try {
    if (fields[0] == "Fix") {
      HandleFix(fields);
    } else if (fields[0] == "Status") {
      HandleStatus(fields);
    } else {
      ++stats_.other_rows;
    }
  } catch (const Malformed&) {
    ++stats_.malformed;
  }
}

void GnssLoggerDecoder::HandleFix(const std::vector<std::string_view>& f) {
  const auto& columns = columns_.at("Fix");
  const auto field = [&](std::initializer_list<std::string_view> names) -> std::string_view {
    for (const std::string_view name : names) {
      const auto it = columns.find(name);
      if (it != columns.end()) return it->second < f.size() ? f[it->second] : std::string_view();
    }
    return {};
  };
  if (!SameText(field({"Provider"}), provider_)) {
    ++stats_.other_rows;
    return;
  }
  const std::optional<double> lat = Number(field({"LatitudeDegrees", "Latitude"}));
  const std::optional<double> lon = Number(field({"LongitudeDegrees", "Longitude"}));
  const std::optional<double> time_ms = Number(field({"UnixTimeMillis", "(UTC)TimeInMs"}));
  if (!lat || !lon || !time_ms || std::abs(*lat) > 90.0 || std::abs(*lon) > 180.0) {
    throw Malformed{};
  }
  GnssEpoch epoch;
  epoch.SetUnixTime(*time_ms / 1000.0);
  GnssFix fix;
  fix.latitude_deg = *lat;
  fix.longitude_deg = *lon;
  // Android's altitude is above the WGS-84 ellipsoid.
  fix.altitude_ellipsoid_m = Number(field({"AltitudeMeters", "Altitude"}));
  fix.quality = 1;
  fix.horizontal_accuracy_m = Number(field({"AccuracyMeters", "Accuracy"}));
  epoch.fix = fix;
  ++stats_.fix_rows;
  EmitPendingFix();
  pending_fix_ = std::move(epoch);
}

void GnssLoggerDecoder::HandleStatus(const std::vector<std::string_view>& f) {
  const auto& columns = columns_.at("Status");
  const auto field = [&](std::string_view name) -> std::string_view {
    const auto it = columns.find(name);
    return it != columns.end() && it->second < f.size() ? f[it->second] : std::string_view();
  };
  const std::optional<double> time_ms = Number(field("UnixTimeMillis"));
  const std::optional<double> count = Number(field("SignalCount"));
  const std::optional<double> index = Number(field("SignalIndex"));
  const std::optional<double> type = Number(field("ConstellationType"));
  const std::optional<double> svid = Number(field("Svid"));
  if (!time_ms || !count || !index || !type || !svid || *count < 1 || *index < 0 ||
      *index >= *count) {
    throw Malformed{};
  }
  const auto t = static_cast<std::int64_t>(*time_ms);
  // A new callback starts at index 0 (an unfinished one is dropped).
  if (*index == 0 || !group_time_ms_ || *group_time_ms_ != t) {
    group_ = GnssEpoch{};
    group_.SetUnixTime(static_cast<double>(t) / 1000.0);
    group_time_ms_ = t;
    group_count_ = static_cast<int>(*count);
  }
  SatelliteInView sat;
  sat.nmea_id = static_cast<int>(*svid);
  sat.constellation = AndroidConstellation(static_cast<int>(*type));
  sat.svid = sat.constellation == Constellation::kUnknown ? 0 : sat.nmea_id;
  sat.carrier_frequency_hz = Number(field("CarrierFrequencyHz"));
  sat.snr_dbhz = Number(field("Cn0DbHz"));
  const std::optional<double> az = Number(field("AzimuthDegrees"));
  const std::optional<double> el = Number(field("ElevationDegrees"));
  if (az && *az >= 0.0 && *az < 360.0) sat.azimuth_deg = az;
  if (el && std::abs(*el) <= 90.0) sat.elevation_deg = el;
  group_.satellites.push_back(std::move(sat));
  ++stats_.status_rows;
  if (static_cast<int>(*index) != group_count_ - 1) return;
  // The callback is complete: one epoch, with the fix of the last second.
  if (pending_fix_) {
    const double dt = *group_.UnixTime() - *pending_fix_->UnixTime();
    if (dt >= 0.0 && dt <= 1.0) {
      group_.fix = pending_fix_->fix;
      pending_fix_.reset();
    } else {
      EmitPendingFix();
    }
  }
  done_.push_back(std::move(group_));
  group_ = GnssEpoch{};
  group_time_ms_.reset();
}

void GnssLoggerDecoder::EmitPendingFix() {
  if (pending_fix_) done_.push_back(std::move(*pending_fix_));
  pending_fix_.reset();
}

void GnssLoggerDecoder::Finish() { EmitPendingFix(); }

std::vector<GnssEpoch> GnssLoggerDecoder::TakeEpochs() { return std::exchange(done_, {}); }

}  // namespace fleetmap::gnss

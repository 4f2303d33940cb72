#include "core/gnss/nmea.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <tuple>
#include <utility>

#include <fmt/format.h>

#include "core/gnss/text_fields.h"

namespace fleetmap::gnss {
namespace {

using internal::Malformed;
using internal::Number;
using internal::SplitFields;

// gpsd reads GSV numbers with atoi(): leading digits, anything after ignored.
int Atoi(std::string_view field) {
  int v = 0;
  std::size_t i = 0;
  const bool negative = !field.empty() && field[0] == '-';
  if (negative || (!field.empty() && field[0] == '+')) i = 1;
  for (; i < field.size() && field[i] >= '0' && field[i] <= '9'; ++i) {
    v = v * 10 + (field[i] - '0');
    if (v > 1'000'000) break;
  }
  return negative ? -v : v;
}

std::string_view Field(const std::vector<std::string_view>& f, std::size_t i) {
  return i < f.size() ? f[i] : std::string_view();
}

// hhmmss.sss -> seconds of the day.
std::optional<double> TimeOfDay(std::string_view field) {
  if (field.empty()) return std::nullopt;
  if (field.size() < 6) throw Malformed{};
  const std::optional<double> v = Number(field);
  const double hh = std::floor(*v / 10000.0);
  const double mm = std::floor((*v - hh * 10000.0) / 100.0);
  const double ss = *v - hh * 10000.0 - mm * 100.0;
  if (hh > 23 || mm > 59 || ss >= 61.0) throw Malformed{};
  return hh * 3600.0 + mm * 60.0 + ss;
}

// (d)ddmm.mmmm and hemisphere -> signed degrees.
std::optional<double> Degrees(std::string_view value, std::string_view hemisphere, double max_deg) {
  if (value.empty()) return std::nullopt;
  const double v = *Number(value);
  const double deg = std::floor(v / 100.0);
  const double minutes = v - deg * 100.0;
  if (minutes >= 60.0 || deg > max_deg) throw Malformed{};
  double d = deg + minutes / 60.0;
  if (hemisphere == "S" || hemisphere == "W") {
    d = -d;
  } else if (hemisphere != "N" && hemisphere != "E") {
    throw Malformed{};
  }
  if (std::abs(d) > max_deg) throw Malformed{};
  return d;
}

std::string IsoDate(int year, int month, int day) {
  if (month < 1 || month > 12 || day < 1 || day > 31) throw Malformed{};
  return fmt::format("{:04d}-{:02d}-{:02d}", year, month, day);
}

// RMC's ddmmyy; two-digit years are 1980-2079 (GPS time starts in 1980).
std::optional<std::string> RmcDate(std::string_view field) {
  if (field.empty()) return std::nullopt;
  if (field.size() != 6) throw Malformed{};
  const int v = Atoi(field);
  const int yy = v % 100;
  return IsoDate(yy < 80 ? 2000 + yy : 1900 + yy, (v / 100) % 100, v / 10000);
}

bool Hex(char c, int& v) {
  if (c >= '0' && c <= '9') {
    v = c - '0';
  } else if (c >= 'A' && c <= 'F') {
    v = c - 'A' + 10;
  } else if (c >= 'a' && c <= 'f') {
    v = c - 'a' + 10;
  } else {
    return false;
  }
  return true;
}

}  // namespace

std::string_view ConstellationName(Constellation c) {
  switch (c) {
    case Constellation::kGps:
      return "GPS";
    case Constellation::kSbas:
      return "SBAS";
    case Constellation::kGalileo:
      return "Galileo";
    case Constellation::kBeidou:
      return "BeiDou";
    case Constellation::kImes:
      return "IMES";
    case Constellation::kQzss:
      return "QZSS";
    case Constellation::kGlonass:
      return "GLONASS";
    case Constellation::kNavic:
      return "NavIC";
    case Constellation::kUnknown:
      break;
  }
  return "unknown";
}

std::pair<Constellation, int> SatelliteIdentity(std::string_view talker, int id, int system_id) {
  using C = Constellation;
  const auto in = [id](int lo, int hi) { return id >= lo && id <= hi; };
  if (talker == "PQ") {
    // Quectel: the system id says which constellation (4: BeiDou).
    if (system_id == 4) talker = "GB";
  }
  if (talker == "GA") {
    if (in(1, 36)) return {C::kGalileo, id};
    if (in(101, 136)) return {C::kGalileo, id - 100};
    if (in(301, 336)) return {C::kGalileo, id - 300};
    return {C::kUnknown, 0};
  }
  if (talker == "GB" || talker == "BD") {
    if (in(1, 63)) return {C::kBeidou, id};
    if (in(201, 264)) return {C::kBeidou, id - 200};
    return {C::kUnknown, 0};
  }
  if (talker == "GQ" || talker == "QZ") {
    if (in(1, 10)) return {C::kQzss, id};
    if (in(193, 199)) return {C::kQzss, id - 192};
    return {C::kUnknown, 0};
  }
  if (talker == "GL") {
    if (in(65, 96)) return {C::kGlonass, id - 64};
    return {C::kUnknown, 0};
  }
  // GP, GN and the rest: NMEA 4.0's extended ranges.
  if (in(1, 32)) return {C::kGps, id};
  if (in(33, 64)) return {C::kSbas, id + 87};
  if (in(65, 96)) return {C::kGlonass, id - 64};
  if (in(120, 158)) return {C::kSbas, id};
  if (in(193, 199)) return {C::kQzss, id - 192};
  return {C::kUnknown, 0};
}

std::string GnssEpoch::TimeString() const {
  if (!time_of_day_s) return "";
  const double t = *time_of_day_s;
  const int h = static_cast<int>(t / 3600.0);
  const int m = static_cast<int>((t - h * 3600.0) / 60.0);
  const double s = t - h * 3600.0 - m * 60.0;
  const std::string clock = fmt::format("{:02d}:{:02d}:{:06.3f}", h, m, s);
  return date ? *date + "T" + clock + "Z" : clock;
}

std::optional<double> GnssEpoch::UnixTime() const {
  if (!time_of_day_s || !date) return std::nullopt;
  const std::chrono::year_month_day ymd{
      std::chrono::year(std::stoi(date->substr(0, 4))),
      std::chrono::month(static_cast<unsigned>(std::stoi(date->substr(5, 2)))),
      std::chrono::day(static_cast<unsigned>(std::stoi(date->substr(8, 2))))};
  const auto days = std::chrono::sys_days(ymd).time_since_epoch().count();
  return static_cast<double>(days) * 86400.0 + *time_of_day_s;
}

void GnssEpoch::SetUnixTime(double unix_time_s) {
  const double days = std::floor(unix_time_s / 86400.0);
  time_of_day_s = unix_time_s - days * 86400.0;
  const std::chrono::year_month_day ymd{
      std::chrono::sys_days(std::chrono::days(static_cast<long>(days)))};
  date = fmt::format("{:04d}-{:02d}-{:02d}", static_cast<int>(ymd.year()),
                     static_cast<unsigned>(ymd.month()), static_cast<unsigned>(ymd.day()));
}

void NmeaDecoder::AddLine(std::string_view line) {
  ++stats_.lines;
  line = internal::TrimLineEnd(line);
  if (line.empty()) {
    ++stats_.ignored;
    return;
  }
  if (line.front() == '#') {
    ++stats_.ignored;
    // gpsd's test logs give the date of GGA-only streams this way.
    constexpr std::string_view kDate = "# Date:";
    if (line.starts_with(kDate)) {
      std::string_view d = line.substr(kDate.size());
      while (!d.empty() && d.front() == ' ') d.remove_prefix(1);
      if (d.size() >= 10 && d[4] == '-' && d[7] == '-')
        default_date_ = std::string(d.substr(0, 10));
    }
    return;
  }
  if (line.starts_with("$$")) line.remove_prefix(1);  // st-teseo-liv4f's doubled '$'
  if (line.front() != '$') {
    ++stats_.ignored;  // binary packets, AIS '!' sentences, noise
    return;
  }
  std::string_view body = line.substr(1);
  if (const std::size_t star = body.rfind('*'); star != std::string_view::npos) {
    int hi = 0, lo = 0;
    if (star + 3 != body.size() || !Hex(body[star + 1], hi) || !Hex(body[star + 2], lo)) {
      ++stats_.bad_checksum;
      return;
    }
    unsigned sum = 0;
    for (std::size_t i = 0; i < star; ++i) sum ^= static_cast<unsigned char>(body[i]);
    if (sum != static_cast<unsigned>(hi * 16 + lo)) {
      ++stats_.bad_checksum;
      return;
    }
    body = body.substr(0, star);
  }
  const std::vector<std::string_view> fields = SplitFields(body);
  ++stats_.sentences;
  HandleSentence(fields);
}

void NmeaDecoder::HandleSentence(const std::vector<std::string_view>& f) {
  const std::string_view address = f[0];
  const bool gsv = address == "PQGSV" || (address.size() == 5 && address.substr(2) == "GSV");
  if (!gsv && previous_was_gsv_) CloseGsvRun();
  try {
    if (gsv) {
      if (!HandleGsv(f)) ++stats_.malformed;
    } else if (address.size() == 5 && address.front() != 'P') {
      const std::string_view type = address.substr(2);
      if (type == "GGA") {
        const std::optional<double> t = TimeOfDay(Field(f, 1));
        const std::optional<double> lat = Degrees(Field(f, 2), Field(f, 3), 90.0);
        const std::optional<double> lon = Degrees(Field(f, 4), Field(f, 5), 180.0);
        const std::optional<double> quality = Number(Field(f, 6));
        const std::optional<double> used = Number(Field(f, 7));
        const std::optional<double> hdop = Number(Field(f, 8));
        const std::optional<double> alt = Number(Field(f, 9));
        const std::optional<double> sep = Number(Field(f, 11));
        if (t) SetTime(*t);
        if (lat && lon && quality && *quality > 0) {
          GnssFix fix;
          fix.latitude_deg = *lat;
          fix.longitude_deg = *lon;
          fix.quality = static_cast<int>(*quality);
          if (used) fix.satellites_used = static_cast<int>(*used);
          fix.hdop = hdop;
          fix.altitude_msl_m = alt;
          fix.geoid_separation_m = sep;
          if (alt && sep) fix.altitude_ellipsoid_m = *alt + *sep;
          current_.fix = fix;
        }
        if (hdop && !current_.hdop) current_.hdop = hdop;
        current_has_data_ = true;
      } else if (type == "RMC") {
        const std::optional<double> t = TimeOfDay(Field(f, 1));
        const std::optional<double> lat = Degrees(Field(f, 3), Field(f, 4), 90.0);
        const std::optional<double> lon = Degrees(Field(f, 5), Field(f, 6), 180.0);
        const std::optional<std::string> date = RmcDate(Field(f, 9));
        if (t) SetTime(*t);
        if (date) current_.date = last_date_ = date;
        // GGA's fix (with altitude) wins; RMC's only where none came.
        if (Field(f, 2) == "A" && lat && lon && !current_.fix) {
          GnssFix fix;
          fix.latitude_deg = *lat;
          fix.longitude_deg = *lon;
          fix.quality = 1;
          current_.fix = fix;
        }
        current_has_data_ = true;
      } else if (type == "GNS") {
        if (const std::optional<double> t = TimeOfDay(Field(f, 1))) SetTime(*t);
      } else if (type == "GLL") {
        if (const std::optional<double> t = TimeOfDay(Field(f, 5))) SetTime(*t);
      } else if (type == "ZDA") {
        const std::optional<double> t = TimeOfDay(Field(f, 1));
        if (t) SetTime(*t);
        if (!Field(f, 2).empty() && !Field(f, 3).empty() && !Field(f, 4).empty()) {
          current_.date = last_date_ =
              IsoDate(Atoi(Field(f, 4)), Atoi(Field(f, 3)), Atoi(Field(f, 2)));
        }
      } else if (type == "GSA") {
        const std::optional<double> pdop = Number(Field(f, 15));
        const std::optional<double> hdop = Number(Field(f, 16));
        const std::optional<double> vdop = Number(Field(f, 17));
        if (pdop) current_.pdop = pdop;
        if (hdop) current_.hdop = hdop;
        if (vdop) current_.vdop = vdop;
        current_has_data_ = current_has_data_ || pdop || hdop || vdop;
      } else if (type == "GST") {
        NmeaGst gst;
        gst.rms_m = Number(Field(f, 2));
        gst.semi_major_m = Number(Field(f, 3));
        gst.semi_minor_m = Number(Field(f, 4));
        gst.orientation_deg = Number(Field(f, 5));
        gst.sigma_latitude_m = Number(Field(f, 6));
        gst.sigma_longitude_m = Number(Field(f, 7));
        gst.sigma_altitude_m = Number(Field(f, 8));
        if (gst.rms_m || gst.semi_major_m || gst.sigma_latitude_m || gst.sigma_longitude_m) {
          if (const std::optional<double> t = TimeOfDay(Field(f, 1))) SetTime(*t);
          current_.gst = gst;
          current_has_data_ = true;
        }
      }
    }
  } catch (const Malformed&) {
    ++stats_.malformed;
  }
  previous_was_gsv_ = gsv;
}

// gpsd's processGSV (FORMAT.md 2.1): false for a malformed sentence, which
// clears the list.
bool NmeaDecoder::HandleGsv(const std::vector<std::string_view>& f) {
  const std::size_t count = f.size();
  const int total = count > 1 ? Atoi(f[1]) : 0;
  const int part = count > 2 ? Atoi(f[2]) : 0;
  if (count <= 3 || total < 1 || total > 10 || part < 1 || part > total || count % 4 == 3) {
    gsv_list_.clear();
    gsv_run_valid_ = false;
    return false;
  }
  // A run of GSV sentences (any talker, any signal) builds one list; a
  // part 1 clears it only when the sentence before was not a GSV.
  if (part == 1 && !previous_was_gsv_) gsv_list_.clear();
  std::size_t end = count;
  int signal_id = 0, system_id = 0;
  if (count % 4 == 1) {
    signal_id = Atoi(f[count - 1]);
    end = count - 1;
  } else if (count % 4 == 2) {
    signal_id = Atoi(f[count - 2]);
    system_id = Atoi(f[count - 1]);
    end = count - 2;
  }
  const std::string talker(f[0].substr(0, 2));
  for (std::size_t i = 4; i + 4 <= end; i += 4) {
    const std::string_view id = f[i], el = f[i + 1], az = f[i + 2], ss = f[i + 3];
    if (id.empty() || Atoi(id) == 0) continue;
    SatelliteInView sat;
    sat.talker = talker;
    sat.nmea_id = Atoi(id);
    std::tie(sat.constellation, sat.svid) = SatelliteIdentity(talker, sat.nmea_id, system_id);
    sat.signal_id = signal_id;
    sat.system_id = system_id;
    if (!el.empty() && !az.empty()) {
      const int e = Atoi(el);
      int a = Atoi(az);
      if (a == 360) a = 0;
      if (std::abs(e) <= 90) sat.elevation_deg = e;
      if (a >= 0 && a < 360) sat.azimuth_deg = a;
    }
    if (!ss.empty()) sat.snr_dbhz = Atoi(ss);
    gsv_list_.push_back(std::move(sat));
  }
  gsv_run_valid_ = part == total;
  current_has_data_ = true;
  return true;
}

void NmeaDecoder::CloseGsvRun() {
  // A run whose last group is incomplete (cut off) is not an epoch's list.
  if (gsv_run_valid_) current_.satellites = gsv_list_;
  gsv_run_valid_ = false;
}

void NmeaDecoder::SetTime(double time_of_day_s) {
  if (current_.time_of_day_s && std::abs(*current_.time_of_day_s - time_of_day_s) > 1e-6) {
    CloseEpoch();
  }
  current_.time_of_day_s = time_of_day_s;
}

void NmeaDecoder::CloseEpoch() {
  if (current_has_data_) {
    if (!current_.date) current_.date = last_date_ ? last_date_ : default_date_;
    done_.push_back(std::move(current_));
  }
  current_ = GnssEpoch{};
  current_has_data_ = false;
}

void NmeaDecoder::Finish() {
  if (previous_was_gsv_) CloseGsvRun();
  previous_was_gsv_ = false;
  CloseEpoch();
}

std::vector<GnssEpoch> NmeaDecoder::TakeEpochs() { return std::exchange(done_, {}); }

}  // namespace fleetmap::gnss

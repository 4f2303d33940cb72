#ifndef FLEETMAP_CORE_GNSS_NMEA_H_
#define FLEETMAP_CORE_GNSS_NMEA_H_

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

// NMEA 0183 decoding of what the GNSS SNR mapper needs (issue 5; the paper's
// input, ../shared/seeds/001_*, section II): per epoch the fix (GGA, RMC),
// dilutions of precision (GSA), the receiver's error estimate (GST) and the
// satellites in view with elevation, azimuth and SNR (GSV of every talker,
// NMEA 4.10 signal ids). Satellite lists follow gpsd's rules exactly, so that
// gpsd's decoded output can serve as the oracle
// (../shared/gnss-data/FORMAT.md; tests/core/gnss/nmea_gpsd_test.cc).
namespace fleetmap::gnss {

// Numbered as gnssid in u-blox and gpsd (FORMAT.md 2.2).
enum class Constellation {
  kGps = 0,
  kSbas = 1,
  kGalileo = 2,
  kBeidou = 3,
  kImes = 4,
  kQzss = 5,
  kGlonass = 6,
  kNavic = 7,
  kUnknown = -1,
};
std::string_view ConstellationName(Constellation c);

// One satellite signal of a GSV sentence.
struct SatelliteInView {
  std::string talker;  // "GP", "GL", "GA", "GB", "BD", "GQ", "QZ", "GN", "PQ"
  int nmea_id = 0;     // the id field as sent
  Constellation constellation = Constellation::kUnknown;
  int svid = 0;                                // within the constellation; 0 when unknown
  int signal_id = 0;                           // NMEA 4.10 signal id; 0 when the sentence has none
  int system_id = 0;                           // Quectel $PQGSV's system id; 0 when absent
  std::optional<double> elevation_deg;         // [-90, 90]
  std::optional<double> azimuth_deg;           // [0, 360), clockwise from north
  std::optional<double> snr_dbhz;              // C/N0 as the receiver reports it
  std::optional<double> carrier_frequency_hz;  // GnssLogger Status rows only
};

// The identity of an NMEA satellite id sent by a talker (FORMAT.md 2.2):
// constellation and number within it; kUnknown and 0 when the id is in no
// range. system_id: $PQGSV's system id field (0 when absent).
std::pair<Constellation, int> SatelliteIdentity(std::string_view talker, int nmea_id,
                                                int system_id);

// A position fix: from GGA (or RMC where no GGA came), or a GnssLogger Fix row.
struct GnssFix {
  double latitude_deg = 0.0;
  double longitude_deg = 0.0;
  std::optional<double> altitude_msl_m;
  std::optional<double> geoid_separation_m;
  // Above the WGS-84 ellipsoid: GGA's altitude + separation, or Android's.
  std::optional<double> altitude_ellipsoid_m;
  int quality = 0;  // GGA field 6: 1 GPS, 2 DGPS, 4 RTK fixed, 5 RTK float, ...
  std::optional<int> satellites_used;
  std::optional<double> hdop;
  // Android's AccuracyMeters: radius of 68 % horizontal confidence.
  std::optional<double> horizontal_accuracy_m;
};

// The receiver's own error estimate, $xxGST (1 sigma, metres; orientation of
// the semi-major axis in degrees from true north).
struct NmeaGst {
  std::optional<double> rms_m, semi_major_m, semi_minor_m, orientation_deg;
  std::optional<double> sigma_latitude_m, sigma_longitude_m, sigma_altitude_m;
};

// Everything the log said about one instant.
struct GnssEpoch {
  // UTC time of day of the epoch's time-bearing sentences (GGA, RMC, GNS,
  // GLL, ZDA), seconds; the date when RMC, ZDA or the log's "# Date:" gave one.
  std::optional<double> time_of_day_s;
  std::optional<std::string> date;  // yyyy-mm-dd
  std::optional<GnssFix> fix;
  std::optional<double> pdop, hdop, vdop;  // GSA
  std::optional<NmeaGst> gst;
  // The last complete run of GSV sentences in the epoch (gpsd's list).
  std::vector<SatelliteInView> satellites;

  // "yyyy-mm-ddThh:mm:ss.sssZ", or "hh:mm:ss.sss" without a date; empty
  // without a time.
  std::string TimeString() const;
  // Seconds since 1970-01-01 UTC when both date and time are known.
  std::optional<double> UnixTime() const;
  // Sets date and time_of_day_s from seconds since 1970-01-01 UTC.
  void SetUnixTime(double unix_time_s);
};

struct NmeaStats {
  std::int64_t lines = 0;
  std::int64_t sentences = 0;     // framed with a good checksum (or none)
  std::int64_t bad_checksum = 0;  // skipped
  std::int64_t malformed = 0;     // framed, but a field made no sense; skipped
  std::int64_t ignored = 0;       // comments, binary, AIS, empty lines
};

// Feeds a log line by line; completed epochs come out of TakeEpochs().
// Never fails: bad lines are counted in stats() and skipped.
class NmeaDecoder {
 public:
  // One line of a log, with or without CR/LF. "# Date: yyyy-mm-dd" comments
  // set the date for logs whose sentences carry none (as gpsd does).
  void AddLine(std::string_view line);
  // Ends the log: the epoch in progress is completed.
  void Finish();

  // The epochs completed since the last call, in log order.
  std::vector<GnssEpoch> TakeEpochs();

  // The satellite list as gpsd accumulates it (FORMAT.md 2.1): all GSV
  // sentences since the last run boundary, in order.
  const std::vector<SatelliteInView>& gsv_list() const { return gsv_list_; }
  const NmeaStats& stats() const { return stats_; }

 private:
  // fields[0] is the address ("GPGSV"); the checksum is gone.
  void HandleSentence(const std::vector<std::string_view>& fields);
  bool HandleGsv(const std::vector<std::string_view>& fields);
  void SetTime(double time_of_day_s);
  void CloseGsvRun();
  void CloseEpoch();

  NmeaStats stats_;
  std::optional<std::string> default_date_;
  std::optional<std::string> last_date_;
  bool previous_was_gsv_ = false;
  std::vector<SatelliteInView> gsv_list_;
  bool gsv_run_valid_ = false;
  GnssEpoch current_;
  bool current_has_data_ = false;
  std::vector<GnssEpoch> done_;
};

}  // namespace fleetmap::gnss

#endif  // FLEETMAP_CORE_GNSS_NMEA_H_

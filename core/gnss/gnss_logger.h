#ifndef FLEETMAP_CORE_GNSS_GNSS_LOGGER_H_
#define FLEETMAP_CORE_GNSS_GNSS_LOGGER_H_

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "core/gnss/nmea.h"

// Android GnssLogger logs (../shared/gnss-data/FORMAT.md 4): Fix rows give the
// position and Android's 68 % horizontal accuracy, Status rows (one per
// signal, SignalCount of them per GnssStatus callback) the satellites with
// elevation, azimuth and C/N0. Columns are found by the names of the log's
// "# Fix,..." and "# Status,..." header lines (older logs name them
// Latitude, Accuracy, (UTC)TimeInMs, ...), or Android's documented layout
// when a log has no header.
namespace fleetmap::gnss {

// Android's GnssStatus constellation types: 1 GPS, 2 SBAS, 3 GLONASS,
// 4 QZSS, 5 BeiDou, 6 Galileo, 7 IRNSS (NavIC).
Constellation AndroidConstellation(int constellation_type);

struct GnssLoggerStats {
  std::int64_t lines = 0;
  std::int64_t fix_rows = 0;     // of the chosen provider, used
  std::int64_t status_rows = 0;  // used
  std::int64_t other_rows = 0;   // Raw, Accel, other providers' fixes, ...: skipped
  std::int64_t malformed = 0;    // a Fix or Status row whose fields made no sense: skipped
  std::int64_t ignored = 0;      // comments and empty lines
};

// Epochs: each complete Status callback is one, with the latest fix of the
// provider taken within 1 s before it; fixes no callback took are epochs of
// their own. Never fails: bad rows are counted and skipped.
class GnssLoggerDecoder {
 public:
  // provider: the Fix rows used, compared without case ("GPS"; the fused
  // "FLP" and network "NLP" fixes are not GNSS measurements).
  explicit GnssLoggerDecoder(std::string provider = "GPS");

  void AddLine(std::string_view line);
  void Finish();
  std::vector<GnssEpoch> TakeEpochs();
  const GnssLoggerStats& stats() const { return stats_; }

 private:
  void HandleFix(const std::vector<std::string_view>& f);
  void HandleStatus(const std::vector<std::string_view>& f);
  void EmitPendingFix();

  std::string provider_;
  GnssLoggerStats stats_;
  // Column of each name, per row type, from the header.
  std::map<std::string, std::map<std::string, std::size_t, std::less<>>, std::less<>> columns_;
  std::optional<GnssEpoch> pending_fix_;
  std::optional<std::int64_t> group_time_ms_;
  int group_count_ = 0;
  GnssEpoch group_;
  std::vector<GnssEpoch> done_;
};

// True when the first lines of a log look like GnssLogger's rather than NMEA.
bool LooksLikeGnssLogger(std::string_view head);

}  // namespace fleetmap::gnss

#endif  // FLEETMAP_CORE_GNSS_GNSS_LOGGER_H_

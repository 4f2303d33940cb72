#include "core/occupancy/snr_readings.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <tuple>

namespace fleetmap::occupancy {
namespace {

struct Seen {
  std::size_t epoch;
  double time_s;
  double elevation_deg, azimuth_deg;
  double snr_db;
};

// Azimuths interpolated the short way round.
double InterpolateAzimuth(double a, double b, double f) {
  double d = std::fmod(b - a + 540.0, 360.0) - 180.0;
  double v = std::fmod(a + f * d + 360.0, 360.0);
  return v >= 360.0 ? v - 360.0 : v;
}

}  // namespace

std::vector<SnrReading> BuildSnrReadings(const std::vector<gnss::GnssEpoch>& epochs,
                                         const SnrReadingOptions& options) {
  // Times: Unix time, else time of day, else the epoch's index in seconds.
  std::vector<double> time(epochs.size());
  for (std::size_t t = 0; t < epochs.size(); ++t) {
    const std::optional<double> unix = epochs[t].UnixTime();
    time[t] = unix ? *unix : epochs[t].time_of_day_s.value_or(static_cast<double>(t));
  }
  const double t0 = epochs.empty() ? 0.0 : time.front();
  const auto window_of = [&](std::size_t t) {
    return static_cast<long>(std::floor((time[t] - t0) / options.window_s));
  };

  // Per satellite and window, its observations with an SNR, in epoch order.
  using Key = std::tuple<long, int, int>;  // window, constellation, svid
  std::map<Key, std::vector<Seen>> seen;
  for (std::size_t t = 0; t < epochs.size(); ++t) {
    std::map<std::pair<int, int>, Seen> strongest;  // of this epoch
    for (const gnss::SatelliteInView& s : epochs[t].satellites) {
      if (s.constellation == gnss::Constellation::kUnknown || !s.snr_dbhz || !s.elevation_deg ||
          !s.azimuth_deg || *s.elevation_deg < options.elevation_mask_deg) {
        continue;
      }
      const std::pair id(static_cast<int>(s.constellation), s.svid);
      const Seen here{t, time[t], *s.elevation_deg, *s.azimuth_deg, *s.snr_dbhz};
      const auto it = strongest.find(id);
      if (it == strongest.end() || it->second.snr_db < here.snr_db) strongest[id] = here;
    }
    for (const auto& [id, s] : strongest) seen[{window_of(t), id.first, id.second}].push_back(s);
  }

  std::vector<SnrReading> out;
  for (const auto& [key, list] : seen) {
    const auto [window, constellation, svid] = key;
    double omega_hat_db = -INFINITY;  // the largest SNR, dB, of the window
    for (const Seen& s : list) omega_hat_db = std::max(omega_hat_db, s.snr_db);
    for (std::size_t j = 0; j < list.size(); ++j) {
      const Seen& s = list[j];
      const SnrLikelihood lik = EvaluateSnr(s.snr_db, omega_hat_db, options.model);
      out.push_back({s.epoch, static_cast<gnss::Constellation>(constellation), svid,
                     s.elevation_deg, s.azimuth_deg, s.snr_db, false, lik.los, lik.nlos,
                     omega_hat_db});
      if (j + 1 == list.size()) break;
      // Epochs between this observation and the next without one: lost.
      const Seen& next = list[j + 1];
      for (std::size_t t = s.epoch + 1; t < next.epoch; ++t) {
        const double f = (time[t] - s.time_s) / (next.time_s - s.time_s);
        const double el = s.elevation_deg + f * (next.elevation_deg - s.elevation_deg);
        if (el < options.elevation_mask_deg) continue;
        out.push_back({t, static_cast<gnss::Constellation>(constellation), svid, el,
                       InterpolateAzimuth(s.azimuth_deg, next.azimuth_deg, f), std::nullopt, true,
                       options.lost_f_los, options.lost_f_nlos, omega_hat_db});
      }
    }
  }
  std::sort(out.begin(), out.end(), [](const SnrReading& a, const SnrReading& b) {
    return std::tuple(a.epoch, static_cast<int>(a.constellation), a.svid) <
           std::tuple(b.epoch, static_cast<int>(b.constellation), b.svid);
  });
  return out;
}

SnrSpread MeasureSnrSpread(const std::vector<SnrReading>& readings) {
  SnrSpread spread;
  for (const SnrReading& r : readings) {
    if (r.snr_db) spread.below.push_back(*r.snr_db - r.omega_hat_db);
  }
  std::sort(spread.below.begin(), spread.below.end());
  return spread;
}

double SnrSpread::Quantile(double q) const {
  if (below.empty()) return std::numeric_limits<double>::quiet_NaN();
  const double pos = std::clamp(q, 0.0, 1.0) * static_cast<double>(below.size() - 1);
  const auto i = static_cast<std::size_t>(std::floor(pos));
  if (i + 1 >= below.size()) return below.back();
  return below[i] + (pos - static_cast<double>(i)) * (below[i + 1] - below[i]);
}

double SnrSpread::ShareAtLeast(double db) const {
  if (below.empty()) return 0.0;
  const auto first = std::lower_bound(below.begin(), below.end(), db);
  return static_cast<double>(below.end() - first) / static_cast<double>(below.size());
}

}  // namespace fleetmap::occupancy

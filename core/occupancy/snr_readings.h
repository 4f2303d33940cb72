#ifndef FLEETMAP_CORE_OCCUPANCY_SNR_READINGS_H_
#define FLEETMAP_CORE_OCCUPANCY_SNR_READINGS_H_

#include <cstddef>
#include <optional>
#include <vector>

#include "core/gnss/nmea.h"
#include "core/occupancy/snr_model.h"

// From decoded epochs to the SNR readings z_{t,n} of the factor graph, with
// the likelihoods of eq. (2) (paper 001, II.A.1; issue 5):
//  - satellites below the elevation mask (10 degrees) are dropped;
//  - Omega_hat is the largest linear SNR of the same satellite in the same
//    window, mu = Omega_hat_dB - 18 dB;
//  - a satellite lost in the middle of a window (no SNR at an epoch between
//    two epochs of the window where it had one) gets a reading with
//    elevation and azimuth interpolated in time and likelihoods
//    f_LOS = 0.1, f_NLOS = 0.9: losing a signal is evidence of blockage.
// Decisions (docs/gnss.md): a satellite is (constellation, svid); of several
// signals of one satellite in an epoch the strongest is its reading; windows
// are consecutive spans of window_s seconds from the first epoch with a
// time; satellites of unknown identity are dropped.
namespace fleetmap::occupancy {

struct SnrReadingOptions {
  double elevation_mask_deg = 10.0;
  double window_s = 600.0;
  SnrModelOptions model;
  double lost_f_los = 0.1;
  double lost_f_nlos = 0.9;
};

struct SnrReading {
  std::size_t epoch = 0;  // index into the epochs given
  gnss::Constellation constellation = gnss::Constellation::kUnknown;
  int svid = 0;
  double elevation_deg = 0.0;
  double azimuth_deg = 0.0;
  std::optional<double> snr_db;  // none for a lost satellite
  bool interpolated = false;     // a lost satellite's reading
  double f_los = 0.0;
  double f_nlos = 0.0;
  double omega_hat_db = 0.0;  // Omega_hat of its satellite and window, dB
};

// Readings in epoch order, satellites in (constellation, svid) order.
std::vector<SnrReading> BuildSnrReadings(const std::vector<gnss::GnssEpoch>& epochs,
                                         const SnrReadingOptions& options);

// How far below its window's strongest reading each reading lies: the
// distribution the sensor model of eq. (2) describes (LOS Rician about
// Omega_hat, NLOS about Omega_hat - 18 dB). `fleetmap gnss snr-stats` prints
// it for a real log or a simulated scene, so that a scene's channel can be
// compared with a receiver's (docs/gnss.md, "How sharp is the channel").
struct SnrSpread {
  // z - Omega_hat_dB of each reading with an SNR (lost satellites' readings
  // left out), dB (<= 0), ascending.
  std::vector<double> below;
  std::size_t readings() const { return below.size(); }
  // The q-quantile of `below` (linear interpolation between order
  // statistics); NaN when empty.
  double Quantile(double q) const;
  // The share of readings with z - Omega_hat_dB >= db (db <= 0).
  double ShareAtLeast(double db) const;
};
SnrSpread MeasureSnrSpread(const std::vector<SnrReading>& readings);

}  // namespace fleetmap::occupancy

#endif  // FLEETMAP_CORE_OCCUPANCY_SNR_READINGS_H_

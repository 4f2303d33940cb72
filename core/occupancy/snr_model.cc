#include "core/occupancy/snr_model.h"

#include <cmath>
#include <numbers>

namespace fleetmap::occupancy {
namespace {

// log I_0(x) for x >= 0: std::cyl_bessel_i below 500, where it is exact and
// finite; above, the asymptotic series' first terms (relative error < 1e-7).
double LogBesselI0(double x) {
  if (x < 500.0) return std::log(std::cyl_bessel_i(0.0, x));
  return x - 0.5 * std::log(2.0 * std::numbers::pi * x) + std::log1p(1.0 / (8.0 * x));
}

}  // namespace

double RiceDensity(double r, double omega, double k) {
  if (r < 0.0) return 0.0;
  if (r == 0.0) return 0.0;
  // eq. (2): 2(K+1)r/Omega exp(-K - (K+1)r^2/Omega) I_0(2 sqrt(K(K+1)/Omega) r),
  // evaluated in logs so that large arguments do not overflow.
  const double log_f = std::log(2.0 * (k + 1.0) * r / omega) - k - (k + 1.0) * r * r / omega +
                       LogBesselI0(2.0 * std::sqrt(k * (k + 1.0) / omega) * r);
  return std::exp(log_f);
}

double LosDensity(double snr_db, double omega_hat, double k) {
  const double r = std::pow(10.0, snr_db / 20.0);
  return std::log(10.0) / 20.0 * r * RiceDensity(r, omega_hat, k);
}

double NlosDensity(double snr_db, double mu_db, double sigma_db) {
  const double u = (snr_db - mu_db) / sigma_db;
  return std::exp(-0.5 * u * u) / (sigma_db * std::sqrt(2.0 * std::numbers::pi));
}

SnrLikelihood EvaluateSnr(double snr_db, double omega_hat_db, const SnrModelOptions& options) {
  return {LosDensity(snr_db, std::pow(10.0, omega_hat_db / 10.0), options.k_rice),
          NlosDensity(snr_db, omega_hat_db - options.nlos_offset_db, options.nlos_sigma_db)};
}

}  // namespace fleetmap::occupancy

#ifndef FLEETMAP_CORE_OCCUPANCY_SNR_MODEL_H_
#define FLEETMAP_CORE_OCCUPANCY_SNR_MODEL_H_

// The SNR sensor model of paper 001, eq. (2) and Fig. 2: an SNR reading is
// LOS-distributed (Rician) when every cell of its ray is empty, else
// NLOS-distributed (log-normal).
namespace fleetmap::occupancy {

struct SnrModelOptions {
  double k_rice = 2.0;           // K_R, ratio of LOS to diffuse power
  double nlos_offset_db = 18.0;  // mu = Omega_hat_dB - nlos_offset_db
  double nlos_sigma_db = 10.0;   // sigma of the NLOS normal density on the dB scale
};

// f_Rice(r) of eq. (2): the Rician density of the amplitude r >= 0 with total
// power omega (= E[r^2]) and K factor k.
double RiceDensity(double r, double omega, double k);

// f_LOS(r_dB) = (ln 10 / 20) 10^(r_dB/20) f_Rice(10^(r_dB/20)): the Rician
// density after the change of variables to decibels. omega_hat is the
// estimated total channel power, linear (10^(Omega_hat_dB / 10)).
double LosDensity(double snr_db, double omega_hat, double k);

// f_NLOS: the log-normal fading model, a normal density on the dB scale.
double NlosDensity(double snr_db, double mu_db, double sigma_db);

// Both densities of one reading, with the paper's parameters: Omega_hat_dB
// the largest SNR of the same satellite in the same window (linear power
// taken), mu = Omega_hat_dB - offset.
struct SnrLikelihood {
  double los = 0.0;
  double nlos = 0.0;
};
SnrLikelihood EvaluateSnr(double snr_db, double omega_hat_db, const SnrModelOptions& options);

}  // namespace fleetmap::occupancy

#endif  // FLEETMAP_CORE_OCCUPANCY_SNR_MODEL_H_

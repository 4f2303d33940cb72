#ifndef FLEETMAP_CORE_OCCUPANCY_PARTICLES_H_
#define FLEETMAP_CORE_OCCUPANCY_PARTICLES_H_

#include <vector>

#include <Eigen/Core>

#include "core/gnss/nmea.h"

// Position particles of paper 001, II.A.2: K per fix, sampled from
// N(y_t, C_t) (eq. 3). Decision (docs/gnss.md): the particles spread in the
// horizontal plane only, at the fix's height; a Sobol sequence instead of
// random draws, as the issue asks, so that K = 30 covers the Gaussian evenly.
namespace fleetmap::occupancy {

// Point i >= 1 of the 2-D Sobol sequence in [0, 1)^2 (dimension 1: van der
// Corput in base 2; dimension 2: primitive polynomial x + 1, m_j = 1).
Eigen::Vector2d Sobol2d(unsigned i);

// K particles: Sobol points 1..K mapped through the inverse normal CDF and
// the Cholesky factor of horizontal_covariance, around mean (z kept).
std::vector<Eigen::Vector3d> SobolGaussianParticles(const Eigen::Vector3d& mean,
                                                    const Eigen::Matrix2d& horizontal_covariance,
                                                    int k);

struct FixCovarianceOptions {
  // The receiver's user-equivalent range error, 1 sigma, metres: C_t's scale
  // where the log reports no accuracy of its own, by the fix's GGA quality.
  // Decision (docs/gnss.md): RTK and DGPS fixes are far better than a plain
  // fix of the same HDOP, so they get their own UERE.
  double uere_m = 5.0;             // quality 1 (GPS) and any other
  double dgps_uere_m = 1.0;        // quality 2
  double rtk_float_uere_m = 0.5;   // quality 5
  double rtk_fixed_uere_m = 0.05;  // quality 4
};

// C_t of a fix, east-north, m^2: from GST's error ellipse (semi-major and
// minor axes and orientation) or its latitude and longitude sigmas where the
// receiver sends GST; else from Android's 68 % accuracy radius (sigma per
// axis = radius / 1.51, the 68 % point of a 2-D Gaussian); else HDOP x UERE
// (the UERE of the fix's quality) as the horizontal DRMS (sigma per axis =
// HDOP x UERE / sqrt 2). Nullopt without any of these.
std::optional<Eigen::Matrix2d> FixCovariance(const gnss::GnssEpoch& epoch,
                                             const FixCovarianceOptions& options);

}  // namespace fleetmap::occupancy

#endif  // FLEETMAP_CORE_OCCUPANCY_PARTICLES_H_

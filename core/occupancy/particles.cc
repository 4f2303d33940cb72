#include "core/occupancy/particles.h"

#include <boost/math/special_functions/erf.hpp>
#include <cmath>
#include <numbers>

#include <Eigen/Cholesky>

#include "core/common/result.h"

namespace fleetmap::occupancy {

Eigen::Vector2d Sobol2d(unsigned i) {
  // Gray-code-free direct form: x_d(i) = XOR of v_{d,j} over the set bits j of i.
  std::uint32_t x = 0, y = 0;
  std::uint32_t v = 1u << 31;  // dimension 2 direction numbers: v_j = v_{j-1} ^ (v_{j-1} >> 1)
  for (int j = 0; j < 32; ++j) {
    if ((i >> j) & 1u) {
      x ^= 1u << (31 - j);
      y ^= v;
    }
    v ^= v >> 1;
  }
  return {x / 4294967296.0, y / 4294967296.0};
}

std::vector<Eigen::Vector3d> SobolGaussianParticles(const Eigen::Vector3d& mean,
                                                    const Eigen::Matrix2d& horizontal_covariance,
                                                    int k) {
  FLEETMAP_CHECK(k >= 1, "SobolGaussianParticles: k must be >= 1");
  const Eigen::LLT<Eigen::Matrix2d> llt(horizontal_covariance);
  FLEETMAP_CHECK(llt.info() == Eigen::Success, "SobolGaussianParticles: covariance not positive");
  const Eigen::Matrix2d l = llt.matrixL();
  std::vector<Eigen::Vector3d> out;
  out.reserve(static_cast<std::size_t>(k));
  for (int i = 1; i <= k; ++i) {
    const Eigen::Vector2d u = Sobol2d(static_cast<unsigned>(i));
    // Inverse normal CDF: sqrt(2) erf^-1(2u - 1); u = 0 never occurs for i >= 1
    // in dimension 1, and dimension 2 is 0 only at i = 0.
    const Eigen::Vector2d z(std::sqrt(2.0) * boost::math::erf_inv(2.0 * u.x() - 1.0),
                            std::sqrt(2.0) * boost::math::erf_inv(2.0 * u.y() - 1.0));
    const Eigen::Vector2d d = l * z;
    out.push_back(mean + Eigen::Vector3d(d.x(), d.y(), 0.0));
  }
  return out;
}

std::optional<Eigen::Matrix2d> FixCovariance(const gnss::GnssEpoch& epoch,
                                             const FixCovarianceOptions& options) {
  if (epoch.gst) {
    const gnss::NmeaGst& g = *epoch.gst;
    if (g.semi_major_m && g.semi_minor_m && g.orientation_deg && *g.semi_major_m > 0.0 &&
        *g.semi_minor_m > 0.0) {
      // Orientation: of the semi-major axis, degrees clockwise from true north.
      const double a = *g.orientation_deg * std::numbers::pi / 180.0;
      const Eigen::Vector2d major(std::sin(a), std::cos(a));  // east, north
      const Eigen::Vector2d minor(std::cos(a), -std::sin(a));
      return (*g.semi_major_m * *g.semi_major_m) * major * major.transpose() +
             (*g.semi_minor_m * *g.semi_minor_m) * minor * minor.transpose();
    }
    if (g.sigma_latitude_m && g.sigma_longitude_m && *g.sigma_latitude_m > 0.0 &&
        *g.sigma_longitude_m > 0.0) {
      Eigen::Matrix2d c = Eigen::Matrix2d::Zero();
      c(0, 0) = *g.sigma_longitude_m * *g.sigma_longitude_m;
      c(1, 1) = *g.sigma_latitude_m * *g.sigma_latitude_m;
      return c;
    }
  }
  if (!epoch.fix) return std::nullopt;
  double sigma = 0.0;
  if (epoch.fix->horizontal_accuracy_m && *epoch.fix->horizontal_accuracy_m > 0.0) {
    // P(|e| <= r) = 1 - exp(-r^2 / 2 sigma^2) = 0.68  =>  r = 1.5096 sigma.
    sigma = *epoch.fix->horizontal_accuracy_m / std::sqrt(-2.0 * std::log(1.0 - 0.68));
  } else {
    const std::optional<double> hdop = epoch.fix->hdop ? epoch.fix->hdop : epoch.hdop;
    if (!hdop || *hdop <= 0.0) return std::nullopt;
    const double uere = epoch.fix->quality == 4   ? options.rtk_fixed_uere_m
                        : epoch.fix->quality == 5 ? options.rtk_float_uere_m
                        : epoch.fix->quality == 2 ? options.dgps_uere_m
                                                  : options.uere_m;
    sigma = *hdop * uere / std::sqrt(2.0);
  }
  return Eigen::Matrix2d::Identity() * sigma * sigma;
}

}  // namespace fleetmap::occupancy

#include "core/occupancy/shadow_matching.h"

#include <algorithm>
#include <cmath>
#include <random>

#include <Eigen/Cholesky>
#include <Eigen/LU>

#include "core/common/result.h"

namespace fleetmap::occupancy {

ShadowMatchingResult ShadowMatch(const std::vector<gnss::GnssEpoch>& epochs,
                                 const EnuOrigin& origin, const VoxelGrid& grid,
                                 const OccupancyLookup& p_occupied,
                                 const ShadowMatchingOptions& options) {
  FLEETMAP_CHECK(options.particles >= 1, "at least one particle");
  ShadowMatchingResult result;
  const PreparedLog prepared =
      PrepareLog(epochs, origin, options.readings, options.covariance, /*require_time=*/true);
  const std::vector<gnss::GnssEpoch>& usable = prepared.usable;
  const std::vector<std::size_t>& index = prepared.index;
  const std::vector<Eigen::Vector3d>& fixes = prepared.fixes;
  const std::vector<SnrReading>& readings = prepared.readings;
  if (usable.empty()) return result;

  const int n = options.particles;
  std::mt19937_64 rng(options.seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  std::vector<Eigen::Vector4d> state(static_cast<std::size_t>(n));  // x, y, vx, vy
  std::vector<double> log_w(static_cast<std::size_t>(n), 0.0), w(static_cast<std::size_t>(n));
  std::vector<std::int64_t> ray;
  std::size_t r = 0;
  double previous_time = 0.0;
  for (std::size_t t = 0; t < usable.size(); ++t) {
    const Eigen::Vector3d& y = fixes[t];
    const Eigen::Matrix2d c = *FixCovariance(usable[t], options.covariance);
    const double time = *usable[t].UnixTime();
    if (t == 0) {
      // Initialized from the first fix's Gaussian.
      const Eigen::Matrix2d l = c.llt().matrixL();
      for (Eigen::Vector4d& s : state) {
        const Eigen::Vector2d p = y.head<2>() + l * Eigen::Vector2d(normal(rng), normal(rng));
        s << p, options.initial_speed_sigma_mps * normal(rng),
            options.initial_speed_sigma_mps * normal(rng);
      }
    } else {
      // Constant velocity, white acceleration: x += v dt + a dt^2 / 2, v += a dt.
      const double dt = std::max(0.0, time - previous_time);
      for (Eigen::Vector4d& s : state) {
        const Eigen::Vector2d a(options.acceleration_sigma_mps2 * normal(rng),
                                options.acceleration_sigma_mps2 * normal(rng));
        s.head<2>() += s.tail<2>() * dt + 0.5 * a * dt * dt;
        s.tail<2>() += a * dt;
      }
    }
    previous_time = time;
    // Weights: the fix (eq. 3) and every reading of the epoch (eq. 2, map frozen).
    const Eigen::Matrix2d c_inv = c.inverse();
    const std::size_t first = r;
    while (r < readings.size() && readings[r].epoch == t) ++r;
    for (int k = 0; k < n; ++k) {
      const Eigen::Vector2d d = state[k].head<2>() - y.head<2>();
      double lw = -0.5 * d.dot(c_inv * d);
      const Eigen::Vector3d x(state[k].x(), state[k].y(), y.z());
      for (std::size_t i = first; i < r; ++i) {
        ray.clear();
        grid.TraceRay(x, SatelliteDirection(readings[i].elevation_deg, readings[i].azimuth_deg),
                      ray);
        double gamma = 1.0;
        for (const std::int64_t cell : ray) gamma *= 1.0 - p_occupied(cell);
        lw += std::log(gamma * readings[i].f_los + (1.0 - gamma) * readings[i].f_nlos);
      }
      log_w[k] += lw;
    }
    const double top = *std::max_element(log_w.begin(), log_w.end());
    double sum = 0.0, sum_sq = 0.0;
    for (int k = 0; k < n; ++k) sum += w[k] = std::exp(log_w[k] - top);
    for (int k = 0; k < n; ++k) {
      w[k] /= sum;
      sum_sq += w[k] * w[k];
    }
    PositionEstimate e;
    for (int k = 0; k < n; ++k) e.mean += w[k] * Eigen::Vector3d(state[k].x(), state[k].y(), y.z());
    for (int k = 0; k < n; ++k) {
      const Eigen::Vector3d d = Eigen::Vector3d(state[k].x(), state[k].y(), y.z()) - e.mean;
      e.covariance += w[k] * d * d.transpose();
    }
    result.positions.push_back(e);
    result.epoch_of.push_back(index[t]);
    // Systematic resampling below the effective sample size threshold.
    if (1.0 / sum_sq < options.resample_below * n) {
      ++result.resamplings;
      std::vector<Eigen::Vector4d> next(state.size());
      const double step = 1.0 / n;
      double u = std::uniform_real_distribution<double>(0.0, step)(rng);
      double cumulative = w[0];
      int j = 0;
      for (int k = 0; k < n; ++k) {
        while (u > cumulative && j + 1 < n) cumulative += w[++j];
        next[k] = state[j];
        u += step;
      }
      state = std::move(next);
      std::fill(log_w.begin(), log_w.end(), 0.0);
    } else {
      for (int k = 0; k < n; ++k) log_w[k] = std::log(std::max(w[k], 1e-300));
    }
  }
  return result;
}

}  // namespace fleetmap::occupancy

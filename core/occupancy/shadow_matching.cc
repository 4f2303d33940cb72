#include "core/occupancy/shadow_matching.h"

#include <algorithm>
#include <cmath>
#include <random>

#include <Eigen/Cholesky>
#include <Eigen/LU>

#include "core/common/result.h"

namespace fleetmap::occupancy {
namespace {

// The Rauch-Tung-Striebel pass of ShadowMatch's smoothing (see the header):
// epoch t + 1's predicted moments are predicted_*[t], reached from epoch t
// over step_dt[t]. Writes the smoothed positions (x, y; the height kept) and
// their covariances into positions.
void SmoothBackwards(const std::vector<Eigen::Vector4d>& filtered_mean,
                     const std::vector<Eigen::Matrix4d>& filtered_cov,
                     const std::vector<Eigen::Vector4d>& predicted_mean,
                     const std::vector<Eigen::Matrix4d>& predicted_cov,
                     const std::vector<double>& step_dt, std::vector<PositionEstimate>& positions) {
  const std::size_t n = filtered_mean.size();
  if (n < 2) return;
  Eigen::Vector4d mean = filtered_mean[n - 1];
  Eigen::Matrix4d cov = filtered_cov[n - 1];
  for (std::size_t t = n - 1; t-- > 0;) {
    Eigen::Matrix4d f = Eigen::Matrix4d::Identity();
    f(0, 2) = f(1, 3) = step_dt[t];
    // A predicted covariance can be singular (every particle resampled from
    // one, dt = 0): a tiny ridge keeps the gain finite; it changes nothing
    // where the covariance is well conditioned.
    const Eigen::Matrix4d predicted = predicted_cov[t] + 1e-9 * Eigen::Matrix4d::Identity();
    const Eigen::Matrix4d gain =
        predicted.ldlt().solve(f * filtered_cov[t]).transpose();  // P_t|t F' P_t+1|t^-1
    mean = filtered_mean[t] + gain * (mean - predicted_mean[t]);
    cov = filtered_cov[t] + gain * (cov - predicted_cov[t]) * gain.transpose();
    positions[t].mean.head<2>() = mean.head<2>();
    positions[t].covariance.topLeftCorner<2, 2>() = cov.topLeftCorner<2, 2>();
  }
}

}  // namespace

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
  // The 4-D moments the smoother needs, per epoch.
  using Vector4 = Eigen::Vector4d;
  using Matrix4 = Eigen::Matrix4d;
  const auto moments = [&](const std::vector<double>* weights, Vector4& mean, Matrix4& cov) {
    mean.setZero();
    cov.setZero();
    for (int k = 0; k < n; ++k) mean += (weights ? (*weights)[k] : 1.0 / n) * state[k];
    for (int k = 0; k < n; ++k) {
      const Vector4 d = state[k] - mean;
      cov += (weights ? (*weights)[k] : 1.0 / n) * d * d.transpose();
    }
  };
  std::vector<Vector4> filtered_mean, predicted_mean;
  std::vector<Matrix4> filtered_cov, predicted_cov;
  std::vector<double> step_dt;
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
      if (options.smooth) {
        // Predicted: the propagated particles with the last weights (kept
        // in log_w between epochs).
        const double top = *std::max_element(log_w.begin(), log_w.end());
        double sum = 0.0;
        for (int k = 0; k < n; ++k) sum += w[k] = std::exp(log_w[k] - top);
        for (int k = 0; k < n; ++k) w[k] /= sum;
        Vector4 mean;
        Matrix4 cov;
        moments(&w, mean, cov);
        predicted_mean.push_back(mean);
        predicted_cov.push_back(cov);
        step_dt.push_back(dt);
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
    if (options.smooth) {
      Vector4 mean;
      Matrix4 cov;
      moments(&w, mean, cov);
      filtered_mean.push_back(mean);
      filtered_cov.push_back(cov);
    }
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
  if (options.smooth)
    SmoothBackwards(filtered_mean, filtered_cov, predicted_mean, predicted_cov, step_dt,
                    result.positions);
  return result;
}

}  // namespace fleetmap::occupancy

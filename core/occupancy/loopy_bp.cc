#include "core/occupancy/loopy_bp.h"

#include <algorithm>
#include <cmath>

#include "core/common/result.h"

namespace fleetmap::occupancy {
namespace {

// Messages towards a cell that is certainly empty would make gamma / u(0)
// divide by zero; beliefs never reach exactly 0 or 1 in floating point.
constexpr double kMinMessage = 1e-12;
// Below this a ray's gamma is recomputed in logs (doubles underflow at 1e-308).
constexpr double kTinyGamma = 1e-200;

}  // namespace

double LoopyBpResult::Occupancy(std::int64_t cell) const {
  const auto it = std::lower_bound(cells.begin(), cells.end(), cell);
  if (it == cells.end() || *it != cell) return -1.0;
  return p_occupied[static_cast<std::size_t>(it - cells.begin())];
}

LoopyBpResult RunLoopyBp(const std::vector<int>& num_particles,
                         const std::vector<SnrFactor>& factors, const LoopyBpOptions& options) {
  FLEETMAP_CHECK(options.damping >= 0.0 && options.damping < 1.0, "damping must be in [0, 1)");
  FLEETMAP_CHECK(options.prior_occupied > 0.0 && options.prior_occupied < 1.0,
                 "prior_occupied must be in (0, 1)");
  LoopyBpResult result;
  const std::size_t num_epochs = num_particles.size();
  const std::size_t num_factors = factors.size();

  // Cells: every cell some ray crosses, numbered densely.
  for (const SnrFactor& f : factors) {
    FLEETMAP_CHECK(f.epoch >= 0 && static_cast<std::size_t>(f.epoch) < num_epochs,
                   "factor epoch out of range");
    FLEETMAP_CHECK(static_cast<int>(f.rays.size()) == num_particles[f.epoch],
                   "a factor needs one ray per particle of its epoch");
    FLEETMAP_CHECK(std::isfinite(f.f_los) && std::isfinite(f.f_nlos) && f.f_los >= 0.0 &&
                       f.f_nlos >= 0.0 && f.f_los + f.f_nlos > 0.0,
                   "factor densities must be finite, >= 0 and not both 0");
    for (const auto& ray : f.rays) result.cells.insert(result.cells.end(), ray.begin(), ray.end());
  }
  std::sort(result.cells.begin(), result.cells.end());
  result.cells.erase(std::unique(result.cells.begin(), result.cells.end()), result.cells.end());
  const std::size_t num_cells = result.cells.size();
  const auto local = [&](std::int64_t cell) {
    return static_cast<std::uint32_t>(
        std::lower_bound(result.cells.begin(), result.cells.end(), cell) - result.cells.begin());
  };

  // Edges (f, i) for i in M(f) = U_k M(f, k); rays as edge indices.
  std::vector<std::size_t> edge_begin(num_factors + 1, 0);
  std::vector<std::uint32_t> edge_cell;
  std::vector<std::size_t> ray_begin;  // per (f, k), into ray_edges
  std::vector<std::uint32_t> ray_edges;
  std::vector<std::size_t> factor_ray(num_factors + 1, 0);  // first (f, k) of factor f
  std::vector<std::uint32_t> scratch;
  for (std::size_t f = 0; f < num_factors; ++f) {
    edge_begin[f] = edge_cell.size();
    factor_ray[f] = ray_begin.size();
    scratch.clear();
    for (const auto& ray : factors[f].rays) {
      for (const std::int64_t c : ray) scratch.push_back(local(c));
    }
    std::sort(scratch.begin(), scratch.end());
    scratch.erase(std::unique(scratch.begin(), scratch.end()), scratch.end());
    edge_cell.insert(edge_cell.end(), scratch.begin(), scratch.end());
    for (const auto& ray : factors[f].rays) {
      ray_begin.push_back(ray_edges.size());
      for (const std::int64_t c : ray) {
        const auto pos =
            std::lower_bound(scratch.begin(), scratch.end(), local(c)) - scratch.begin();
        ray_edges.push_back(static_cast<std::uint32_t>(edge_begin[f] + pos));
      }
    }
  }
  edge_begin[num_factors] = edge_cell.size();
  factor_ray[num_factors] = ray_begin.size();
  ray_begin.push_back(ray_edges.size());
  const std::size_t num_edges = edge_cell.size();
  result.num_edges = static_cast<std::int64_t>(num_edges);
  result.num_ray_cells = static_cast<std::int64_t>(ray_edges.size());

  // Priors per cell (log P(m = 0), log P(m = 1)).
  std::vector<double> prior0(num_cells), prior1(num_cells);
  for (std::size_t c = 0; c < num_cells; ++c) {
    double p = options.prior_occupied;
    if (const auto it = options.prior_map.find(result.cells[c]); it != options.prior_map.end()) {
      p = std::clamp(it->second, kMinMessage, 1.0 - kMinMessage);
    }
    prior0[c] = std::log1p(-p);
    prior1[c] = std::log(p);
  }

  // Messages: U_{f->i}(0) per edge (U(1) = 1 - U(0)), u_{i->f}(0) per edge,
  // V_{f->t}(x^k) and v_{t->f}(x^k) per (f, k). Flat to start.
  std::vector<double> U0(num_edges, 0.5), u0(num_edges, 0.5);
  std::vector<double> V(ray_begin.size() - 1), v(ray_begin.size() - 1);
  std::vector<double> log_U0(num_edges), log_U1(num_edges), log_V(V.size());
  for (std::size_t f = 0; f < num_factors; ++f) {
    const double k = static_cast<double>(factors[f].rays.size());
    for (std::size_t r = factor_ray[f]; r < factor_ray[f + 1]; ++r) V[r] = v[r] = 1.0 / k;
  }

  std::vector<double> L0(num_cells), L1(num_cells), belief(num_cells), previous(num_cells, -1.0);
  result.particle_weights.resize(num_epochs);
  for (std::size_t t = 0; t < num_epochs; ++t) {
    result.particle_weights[t].assign(static_cast<std::size_t>(num_particles[t]),
                                      1.0 / std::max(1, num_particles[t]));
  }
  std::vector<std::vector<double>> log_bt(num_epochs);
  std::vector<double> acc_v, acc_b0, acc_s, gamma, log_gamma, vun;

  for (int iteration = 0;; ++iteration) {
    // Step 1: beliefs and variable-to-factor messages.
    L0 = prior0;
    L1 = prior1;
    // The logarithms of every message once: beliefs sum them, and the
    // outgoing messages take their own back out.
    for (std::size_t e = 0; e < num_edges; ++e) {
      log_U0[e] = std::log(std::max(U0[e], kMinMessage));
      log_U1[e] = std::log(std::max(1.0 - U0[e], kMinMessage));
      L0[edge_cell[e]] += log_U0[e];
      L1[edge_cell[e]] += log_U1[e];
    }
    double residual_sum = 0.0;
    for (std::size_t c = 0; c < num_cells; ++c) {
      belief[c] = 1.0 / (1.0 + std::exp(L0[c] - L1[c]));
      if (previous[c] >= 0.0) residual_sum += 2.0 * std::abs(belief[c] - previous[c]);
    }
    for (std::size_t e = 0; e < num_edges; ++e) {
      const std::uint32_t c = edge_cell[e];
      u0[e] =
          std::max(1.0 / (1.0 + std::exp((L1[c] - log_U1[e]) - (L0[c] - log_U0[e]))), kMinMessage);
    }
    if (options.update_positions) {
      for (std::size_t t = 0; t < num_epochs; ++t) log_bt[t].assign(num_particles[t], 0.0);
      for (std::size_t f = 0; f < num_factors; ++f) {
        auto& lb = log_bt[factors[f].epoch];
        for (std::size_t r = factor_ray[f], k = 0; r < factor_ray[f + 1]; ++r, ++k) {
          log_V[r] = std::log(std::max(V[r], kMinMessage));
          lb[k] += log_V[r];
        }
      }
      for (std::size_t t = 0; t < num_epochs; ++t) {
        auto& lb = log_bt[t];
        if (lb.empty()) continue;
        const double top = *std::max_element(lb.begin(), lb.end());
        double sum = 0.0;
        for (const double x : lb) sum += std::exp(x - top);
        std::vector<double>& b = result.particle_weights[t];
        for (std::size_t k = 0; k < lb.size(); ++k) {
          const double fresh = std::exp(lb[k] - top) / sum;
          residual_sum += std::abs(fresh - b[k]);
          b[k] = fresh;
        }
      }
      for (std::size_t f = 0; f < num_factors; ++f) {
        const auto& lb = log_bt[factors[f].epoch];
        double top = -INFINITY;
        for (std::size_t r = factor_ray[f], k = 0; r < factor_ray[f + 1]; ++r, ++k) {
          top = std::max(top, lb[k] - log_V[r]);
        }
        double sum = 0.0;
        for (std::size_t r = factor_ray[f], k = 0; r < factor_ray[f + 1]; ++r, ++k) {
          sum += v[r] = std::exp(lb[k] - log_V[r] - top);
        }
        for (std::size_t r = factor_ray[f]; r < factor_ray[f + 1]; ++r) v[r] /= sum;
      }
    }
    previous = belief;
    const std::size_t num_variables = num_cells + (options.update_positions ? num_epochs : 0);
    result.residual =
        iteration == 0
            ? INFINITY
            : residual_sum / static_cast<double>(std::max<std::size_t>(1, num_variables));
    result.iterations = iteration;
    if (options.on_iteration) options.on_iteration(iteration, result.residual);
    if (iteration > 0 && result.residual < options.residual_threshold) {
      result.converged = true;
      break;
    }
    if (iteration == options.max_iterations) break;

    // Step 2: factor-to-variable messages, with damping.
    const double rho = options.damping;
    for (std::size_t f = 0; f < num_factors; ++f) {
      const double scale = std::max(factors[f].f_los, factors[f].f_nlos);
      const double l = factors[f].f_los / scale, n = factors[f].f_nlos / scale;
      const std::size_t first = factor_ray[f], last = factor_ray[f + 1];
      gamma.assign(last - first, 1.0);
      log_gamma.assign(last - first, 0.0);
      vun.assign(last - first, 0.0);
      double vsum = 0.0;
      for (std::size_t r = first; r < last; ++r) {
        // gamma^k = prod over the ray of u_{j->f}(0): a product (a logarithm
        // per cell would cost more than the rest of the iteration), in logs
        // only when it comes near underflow, where gamma^k / u_i(0) must
        // still be exact.
        double g = 1.0;
        for (std::size_t j = ray_begin[r]; j < ray_begin[r + 1]; ++j) g *= u0[ray_edges[j]];
        if (g < kTinyGamma) {
          double lg = 0.0;
          for (std::size_t j = ray_begin[r]; j < ray_begin[r + 1]; ++j)
            lg += std::log(u0[ray_edges[j]]);
          log_gamma[r - first] = lg;
          g = std::exp(lg);
        } else {
          log_gamma[r - first] = NAN;
        }
        gamma[r - first] = g;
        vun[r - first] = gamma[r - first] * l + (1.0 - gamma[r - first]) * n;
        vsum += vun[r - first];
      }
      for (std::size_t r = first; r < last; ++r) {
        V[r] = (1.0 - rho) * vun[r - first] / vsum + rho * V[r];
      }
      // U_{f->i}(m) = alpha + beta(m) for every i in M(f).
      const std::size_t e0 = edge_begin[f], ne = edge_begin[f + 1] - e0;
      acc_v.assign(ne, 0.0);
      acc_b0.assign(ne, 0.0);
      acc_s.assign(ne, 0.0);
      double s_all = 0.0;  // sum_k v^k V^k
      for (std::size_t r = first; r < last; ++r) {
        const double vk = v[r], g = gamma[r - first], lg = log_gamma[r - first];
        const bool tiny = !std::isnan(lg);
        s_all += vk * vun[r - first];
        for (std::size_t j = ray_begin[r]; j < ray_begin[r + 1]; ++j) {
          const std::uint32_t e = ray_edges[j];
          // gamma^k_{t,n,i} = gamma^k / u_{i->f}(0)
          const double g_without = std::min(1.0, tiny ? std::exp(lg - std::log(u0[e])) : g / u0[e]);
          acc_s[e - e0] += vk * vun[r - first];
          acc_b0[e - e0] += vk * (g_without * l + (1.0 - g_without) * n);
          acc_v[e - e0] += vk;
        }
      }
      for (std::size_t i = 0; i < ne; ++i) {
        const double alpha = std::max(0.0, s_all - acc_s[i]);
        const double b0 = alpha + acc_b0[i], b1 = alpha + n * acc_v[i];
        const double fresh = b0 + b1 > 0.0 ? b0 / (b0 + b1) : 0.5;
        U0[e0 + i] = (1.0 - rho) * fresh + rho * U0[e0 + i];
      }
    }
  }
  result.p_occupied = belief;
  return result;
}

PositionEstimate EstimatePosition(const std::vector<Eigen::Vector3d>& particles,
                                  const std::vector<double>& weights) {
  FLEETMAP_CHECK(particles.size() == weights.size() && !particles.empty(),
                 "EstimatePosition: one weight per particle");
  PositionEstimate e;
  double sum = 0.0;
  for (std::size_t k = 0; k < particles.size(); ++k) {
    e.mean += weights[k] * particles[k];
    sum += weights[k];
  }
  e.mean /= sum;
  for (std::size_t k = 0; k < particles.size(); ++k) {
    const Eigen::Vector3d d = particles[k] - e.mean;
    e.covariance += weights[k] / sum * d * d.transpose();
  }
  return e;
}

}  // namespace fleetmap::occupancy

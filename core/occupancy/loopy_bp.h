#ifndef FLEETMAP_CORE_OCCUPANCY_LOOPY_BP_H_
#define FLEETMAP_CORE_OCCUPANCY_LOOPY_BP_H_

#include <cstdint>
#include <functional>
#include <span>
#include <utility>
#include <vector>

#include <Eigen/Core>
#include <absl/container/flat_hash_map.h>

// Occupancy mapping and SLAM from GNSS SNR by loopy belief propagation: the
// factor graph of paper 001, II.B, with the linear-complexity messages.
//
// Variables: the map cells m_i in {0, 1} and the receiver positions x_t in
// {x_t^1 .. x_t^K} (particles). Factors: one f_{t,n} per SNR reading (eq. 2),
// adjacent to x_t and to the cells M(t, n) = U_k M(t, n, k) its rays cross;
// the position factors g_t send flat messages (Fig. 4) and are left out.
namespace fleetmap::occupancy {

// One SNR reading z_{t,n}: f_LOS(z) and f_NLOS(z), and for each particle k of
// its epoch the cells M(t, n, k) of the ray towards the satellite.
struct SnrFactor {
  int epoch = 0;  // t: index into the particle sets
  double f_los = 0.0;
  double f_nlos = 0.0;
  // The rays, one per particle k, one after the other: ray k is
  // cells[ray_end[k - 1] .. ray_end[k]) (from 0 for k = 0). Two arrays per
  // reading, not one per ray: the paper's size has 2e6 rays.
  std::vector<std::int64_t> cells;
  std::vector<std::uint32_t> ray_end;

  std::size_t num_rays() const { return ray_end.size(); }
  std::span<const std::int64_t> ray(std::size_t k) const {
    const std::size_t begin = k == 0 ? 0 : ray_end[k - 1];
    return {cells.data() + begin, ray_end[k] - begin};
  }
  void AddRay(std::span<const std::int64_t> ray_cells) {
    cells.insert(cells.end(), ray_cells.begin(), ray_cells.end());
    ray_end.push_back(static_cast<std::uint32_t>(cells.size()));
  }
};

struct LoopyBpOptions {
  double damping = 0.5;              // rho in [0, 1): new = (1 - rho) computed + rho old
  double residual_threshold = 1e-3;  // R_th on the mean L1 belief residual (II.B.3)
  int max_iterations = 60;
  // The prior P(m_i = 1) of cells not in prior_map (0.5: no information, as
  // in the paper); prior_map gives a hot start (patent: a prior map).
  double prior_occupied = 0.5;
  absl::flat_hash_map<std::int64_t, double> prior_map;
  // A spatially correlated map prior, beyond the paper's independent cells
  // (its eq. 1 allows any p(m); the patent motivates its lattice by "the
  // spatial correlation of real-world map"): a pairwise factor
  // exp(J [m_i = m_j]) per pair of neighbouring_pairs whose cells both some
  // ray crosses, J = neighbour_coupling (0: none, the paper's model). Its
  // message to m_j in log odds is 2 atanh(tanh(J / 2) tanh(l / 2)), l the
  // log odds of m_i without that factor's message to it, damped like the
  // others (docs/gnss.md "A correlated map prior").
  double neighbour_coupling = 0.0;
  std::vector<std::pair<std::int64_t, std::int64_t>> neighbour_pairs;
  // A warm start: cells found here start with this belief instead of their
  // prior (their factor-to-cell messages all start at the same share of the
  // evidence, (odds / prior odds)^(1 / degree)); the prior is unchanged, so
  // the fixed points are the same, only the way there is shorter.
  absl::flat_hash_map<std::int64_t, double> initial_beliefs;
  // false: mapping only, the positions held fixed (messages to and from the
  // particles not updated, each particle weighted 1/K).
  bool update_positions = true;
  // Called after the beliefs of every iteration (0 = the initial ones) with
  // the mean belief residual (infinite at 0): progress for long runs.
  std::function<void(int iteration, double residual)> on_iteration;
  // Threads for the messages (0: one per core). The result does not depend
  // on it: every thread writes only its own factors', cells' or epochs'
  // messages, and sums are taken in a fixed order.
  int num_threads = 0;
};

struct LoopyBpResult {
  std::vector<std::int64_t> cells;                    // every cell some ray crossed, ascending
  std::vector<double> p_occupied;                     // b_i(m_i = 1), same order
  std::vector<std::vector<double>> particle_weights;  // b_t(x_t^k)
  int iterations = 0;
  bool converged = false;
  double residual = 0.0;           // mean belief residual of the last iteration
  std::int64_t num_edges = 0;      // sum over factors of |M(t, n)|
  std::int64_t num_ray_cells = 0;  // sum over factors and particles of |M(t, n, k)|

  // P(m_i = 1) of a grid cell; -1 when no ray crossed it.
  double Occupancy(std::int64_t cell) const;
};

// num_particles[t]: K_t, the size of epoch t's particle set; every factor of
// epoch t has exactly K_t rays.
LoopyBpResult RunLoopyBp(const std::vector<int>& num_particles,
                         const std::vector<SnrFactor>& factors, const LoopyBpOptions& options);

// The belief-weighted mean and covariance of an epoch's particles.
struct PositionEstimate {
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
};
PositionEstimate EstimatePosition(const std::vector<Eigen::Vector3d>& particles,
                                  const std::vector<double>& weights);

}  // namespace fleetmap::occupancy

#endif  // FLEETMAP_CORE_OCCUPANCY_LOOPY_BP_H_

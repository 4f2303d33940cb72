#ifndef FLEETMAP_CORE_OCCUPANCY_SHADOW_MATCHING_H_
#define FLEETMAP_CORE_OCCUPANCY_SHADOW_MATCHING_H_

// Bayesian shadow matching (patent 000, claims 13-17 and Figs. 21, 25): a
// particle filter that localizes one receiver against a frozen occupancy map.
// State: horizontal position and velocity, height held at the fix's; motion:
// constant velocity with white acceleration noise (the patent's "linear
// Gaussian constant velocity model", Fig. 21's motion factors h_t). Weights:
// the fix's Gaussian N(y_t; x, C_t) (eq. 3) times, for every SNR reading,
// the sensor model of eq. (2) with the map's messages frozen,
//   p(z | x) = gamma(x) f_LOS(z) + (1 - gamma(x)) f_NLOS(z),
//   gamma(x) = prod over the ray's cells of (1 - P(m_i = 1)),
// the same expression loopy BP sends to the particles (paper 001, II.B.2),
// with the map held constant. Systematic resampling when the effective
// sample size falls below a fraction of the particles.
//
// Smoothing (options.smooth; the patent's "particle filter or smoother",
// claim 13): a Rauch-Tung-Striebel pass backwards over the filter's own
// Gaussian summaries of the 4-D state (decision, docs/gnss.md): per epoch the
// weighted mean and covariance of the particles after the update (filtered)
// and of the propagated particles before it (predicted), with the linear
// constant-velocity transition F between them,
//   G_t = P_t|t F' P_t+1|t^-1,  m_t = m_t|t + G_t (m_t+1 - m_t+1|t),
//   P_t = P_t|t + G_t (P_t+1 - P_t+1|t) G_t'.
// Exact for a linear Gaussian motion model; here it carries the later
// epochs' evidence back through the motion model without a second pass over
// the readings (an O(N^2) particle smoother would cost 10^9 transition
// evaluations on the city crowd).

#include <cstdint>
#include <functional>
#include <vector>

#include "core/gnss/nmea.h"
#include "core/occupancy/gnss_mapper.h"
#include "core/occupancy/voxel_grid.h"

namespace fleetmap::occupancy {

struct ShadowMatchingOptions {
  int particles = 500;
  double acceleration_sigma_mps2 = 0.5;  // white acceleration noise, per axis
  double initial_speed_sigma_mps = 1.0;  // per axis, around 0
  double resample_below = 0.5;           // ESS / particles
  std::uint64_t seed = 1;
  bool smooth = false;  // positions: smoothed (RTS on the filter's moments), not filtered
  SnrReadingOptions readings;
  FixCovarianceOptions covariance;
};

// P(m = 1) of a cell of the grid (the frozen map).
using OccupancyLookup = std::function<double(std::int64_t cell)>;

// The filtered (or, with options.smooth, smoothed) position of every epoch
// with a fix and a time (in order), with its covariance, and which epoch of
// the log it belongs to.
struct ShadowMatchingResult {
  std::vector<PositionEstimate> positions;
  std::vector<std::size_t> epoch_of;
  int resamplings = 0;
};

ShadowMatchingResult ShadowMatch(const std::vector<gnss::GnssEpoch>& epochs,
                                 const EnuOrigin& origin, const VoxelGrid& grid,
                                 const OccupancyLookup& p_occupied,
                                 const ShadowMatchingOptions& options);

}  // namespace fleetmap::occupancy

#endif  // FLEETMAP_CORE_OCCUPANCY_SHADOW_MATCHING_H_

#ifndef FLEETMAP_CORE_OCCUPANCY_LOG_ODDS_MAP_H_
#define FLEETMAP_CORE_OCCUPANCY_LOG_ODDS_MAP_H_

// Incremental occupancy mapping in log-odds with an inverse sensor model,
// for online agents (patent 000, claim 8 and Fig. 24: "updating prior cells
// with a log-odds occupancy probability; updating a current cell with an
// inverse sensor model when the current cell is an intersected cell").
//
// The patent does not give the inverse sensor model. Decision
// (docs/gnss.md): the exact posterior of one cell given one reading alone,
// under the model of paper 001 with independent cells of prior p0. A ray of
// n cells is clear with probability (1 - p0)^n; the reading z makes it
// blocked with probability
//   P(NLOS | z) = f_NLOS(z) (1 - (1 - p0)^n) / (f_LOS(z) (1 - p0)^n + f_NLOS(z) (1 - (1 - p0)^n)),
// and a cell of a blocked ray is occupied with probability
// p0 / (1 - (1 - p0)^n), of a clear one never, so
//   P(m_i = 1 | z) = P(NLOS | z) p0 / (1 - (1 - p0)^n).
// Each reading adds logit P(m_i = 1 | z) - logit p0 to every cell of its ray
// (the classic occupancy-grid update, which treats readings as
// independent), clamped to +-clamp_log_odds so that the map stays
// revisable.

#include <cmath>
#include <cstdint>
#include <vector>

#include <Eigen/Core>
#include <absl/container/flat_hash_map.h>

#include "core/occupancy/voxel_grid.h"

namespace fleetmap::occupancy {

// P(m = 1) of log-odds l: the logistic function 1 / (1 + e^-l).
inline double ProbabilityOfLogOdds(double l) { return 1.0 / (1.0 + std::exp(-l)); }

struct LogOddsOptions {
  double prior_occupied = 0.2;  // p0
  double clamp_log_odds = 8.0;
};

class LogOddsMap {
 public:
  LogOddsMap(const VoxelGrid& grid, const LogOddsOptions& options);

  // One SNR reading from a receiver at `receiver` (ENU) towards a
  // satellite at (elevation, azimuth), with its two likelihoods.
  void AddReading(const Eigen::Vector3d& receiver, double elevation_deg, double azimuth_deg,
                  double f_los, double f_nlos);

  // P(m_i = 1) of a cell: p0 where no reading reached it.
  double Probability(std::int64_t cell) const;
  // The cells some ray crossed, ascending, and their probabilities.
  std::vector<std::int64_t> ObservedCells() const;
  std::int64_t num_readings() const { return num_readings_; }

 private:
  const VoxelGrid& grid_;
  LogOddsOptions options_;
  double prior_log_odds_;
  absl::flat_hash_map<std::int64_t, double> log_odds_;  // minus the prior's
  std::vector<std::int64_t> ray_;
  std::int64_t num_readings_ = 0;
};

}  // namespace fleetmap::occupancy

#endif  // FLEETMAP_CORE_OCCUPANCY_LOG_ODDS_MAP_H_

#ifndef FLEETMAP_CORE_OCCUPANCY_JOINT_OCCUPANCY_H_
#define FLEETMAP_CORE_OCCUPANCY_JOINT_OCCUPANCY_H_

// The merger's second occupancy mode (issue 5): one loopy BP over the SNR
// readings of every agent (the paper's crowd-sourced batch, 001 II) instead
// of summing each agent's own log-odds map. Agents share their fixes (ENU,
// with the horizontal covariance C_t) and readings (elevation, azimuth and
// the two likelihoods of eq. 2); the mapper keeps each agent's latest batch
// and runs SLAM over all of them, K Sobol particles per fix, on a lattice
// grid over all fixes (the agents' own layout: map_height_m around them
// horizontally, from antenna_height_m below the lowest fix up to
// map_height_m), warm-started from its last result.

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "core/common/result.h"
#include "core/occupancy/gnss_mapper.h"
#include "core/occupancy/loopy_bp.h"
#include "core/occupancy/sparse_occupancy.h"

namespace fleetmap::occupancy {

struct GnssReadingsBatch {
  struct Fix {
    Eigen::Vector3d position = Eigen::Vector3d::Zero();        // ENU, metres
    Eigen::Matrix2d covariance = Eigen::Matrix2d::Identity();  // horizontal C_t, m^2
  };
  struct Reading {
    std::uint32_t fix = 0;  // index into fixes
    double elevation_deg = 0.0, azimuth_deg = 0.0;
    double f_los = 0.0, f_nlos = 0.0;
  };
  std::string agent_id;
  std::string frame_id;  // EnuFrameId
  std::uint64_t revision = 0;
  std::vector<Fix> fixes;
  std::vector<Reading> readings;

  // Errors name the agent, the field and the index: an empty agent or frame
  // id, a position that is not finite, a covariance that is not symmetric
  // positive definite, a reading of an unknown fix, an elevation outside
  // [0, 90] degrees or an azimuth that is not finite, likelihoods that are
  // negative, not finite or both 0.
  Status Validate() const;
};

// The first `epochs` usable epochs of a prepared log as a batch: their fixes
// with C_t (FixCovariance) and their readings. agent_id, frame_id and
// revision are left to the caller.
GnssReadingsBatch ReadingsBatch(const PreparedLog& log, std::size_t epochs,
                                const FixCovarianceOptions& covariance);

struct JointOccupancyOptions {
  int particles_per_fix = 30;  // K
  double cell_m = 5.0;
  double map_height_m = 30.0;
  double antenna_height_m = 1.5;
  LoopyBpOptions bp;       // SLAM (update_positions) by default
  bool warm_start = true;  // start from the last result's beliefs
  // The prior falling with height (GnssMapperOptions::prior_top); the
  // correlated prior is bp.neighbour_coupling.
  std::optional<double> prior_top;
};

struct JointOccupancyRun {
  SparseOccupancyMap map;  // agent_id: the merger's; revision counts the runs
  int iterations = 0;
  bool converged = false;
  double residual = 0.0;  // of the last iteration
  bool warm_started = false;
  std::size_t readings = 0;
  std::size_t fixes = 0;
};

class JointOccupancyMapper {
 public:
  JointOccupancyMapper(std::string merger_id, JointOccupancyOptions options);

  // Keeps the agent's batch if it is newer than the one held: true. An older
  // or equal revision changes nothing (false); an invalid batch, or one in
  // another frame than the first agent's, is an error and changes nothing.
  Result<bool> Submit(GnssReadingsBatch batch);

  // Loopy BP over every agent's readings; the result is also the next run's
  // warm start. An error where no agent has a reading.
  Result<JointOccupancyRun> Run();

  // The agents' batches held, in id order (agent id, revision).
  std::vector<std::pair<std::string, std::uint64_t>> agents() const;

 private:
  std::string merger_id_;
  JointOccupancyOptions options_;
  std::map<std::string, GnssReadingsBatch> latest_;
  std::optional<SparseOccupancyMap> last_;
  std::uint64_t revision_ = 0;
};

}  // namespace fleetmap::occupancy

#endif  // FLEETMAP_CORE_OCCUPANCY_JOINT_OCCUPANCY_H_

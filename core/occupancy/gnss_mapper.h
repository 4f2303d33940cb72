#ifndef FLEETMAP_CORE_OCCUPANCY_GNSS_MAPPER_H_
#define FLEETMAP_CORE_OCCUPANCY_GNSS_MAPPER_H_

// The GNSS SNR mapper end to end (paper 001, II; issue 5): decoded epochs of
// one or more receivers -> fixes in a local ENU frame (GeographicLib) ->
// SNR readings with their likelihoods -> K Sobol particles per fix -> rays
// through the voxel grid -> loopy BP -> occupancy probabilities and
// corrected positions. And the accuracy measures of the issue: map quality
// over observed cells against a ground truth, per height layer, and the
// horizontal error of the raw and the corrected positions.

#include <cstdint>
#include <functional>
#include <map>
#include <optional>
#include <utility>
#include <vector>

#include <Eigen/Core>
#include <absl/container/flat_hash_set.h>

#include "core/gnss/nmea.h"
#include "core/occupancy/log_odds_map.h"
#include "core/occupancy/loopy_bp.h"
#include "core/occupancy/particles.h"
#include "core/occupancy/snr_readings.h"
#include "core/occupancy/voxel_grid.h"

namespace fleetmap::occupancy {

// The local frame: ENU about a geodetic origin.
struct EnuOrigin {
  double latitude_deg = 0.0, longitude_deg = 0.0, height_m = 0.0;
};

struct GnssMapperOptions {
  int particles_per_fix = 30;  // K
  SnrReadingOptions readings;
  FixCovarianceOptions covariance;
  LoopyBpOptions bp;
  // The incremental log-odds map (claim 8) of the raw fixes, and whether it
  // is loopy BP's prior (the patent's "prior map as hot start"), its
  // probabilities kept within [hot_start_min, 1 - hot_start_min].
  LogOddsOptions log_odds;
  bool hot_start_from_log_odds = false;
  double hot_start_min = 0.02;
  // A prior that falls with height, beyond the paper (whose cells all have
  // bp.prior_occupied; docs/gnss.md "A prior that falls with height"): when
  // set, every cell's prior is HeightPrior(grid, cell, bp.prior_occupied,
  // *prior_top). Cells of bp.prior_map keep theirs, and the hot start's
  // cells take the log-odds map's as before.
  std::optional<double> prior_top;
  // Fixes are positions of the antenna; the ground is this far below (where
  // a grid is laid out from the fixes).
  double antenna_height_m = 1.5;
};

// Traces every factor's rays (replacing any): its ray k becomes the ray from
// particles[factors[i].epoch][k] towards directions[i], for all factors in
// parallel (num_threads: as LoopyBpOptions::num_threads).
void TraceFactorRays(const VoxelGrid& grid,
                     const std::vector<std::vector<Eigen::Vector3d>>& particles,
                     const std::vector<Eigen::Vector3d>& directions,
                     std::vector<SnrFactor>& factors, int num_threads = 0);

// One receiver's epochs; epochs without a fix are skipped.
struct ReceiverLog {
  std::vector<gnss::GnssEpoch> epochs;
};

struct GnssMapperResult {
  LoopyBpResult bp;
  // Per epoch that had a fix, over all logs in order: the raw fix and the
  // corrected position (belief-weighted particle mean), ENU; which log and
  // which of its epochs it came from.
  std::vector<Eigen::Vector3d> raw;
  std::vector<PositionEstimate> corrected;
  std::vector<std::size_t> log_of, epoch_of;
  std::size_t num_readings = 0;
};

// A point of the ENU frame as WGS-84 latitude, longitude (degrees) and
// ellipsoidal height (m); GeographicLib's LocalCartesian, as FixesInEnu.
Eigen::Vector3d EnuToGeodetic(const EnuOrigin& origin, const Eigen::Vector3d& enu);

// The fixes of the epochs in ENU about origin (nullopt for an epoch without
// a fix). Ellipsoidal height where the log gives it, else MSL + separation,
// else the origin's height.
std::vector<std::optional<Eigen::Vector3d>> FixesInEnu(const std::vector<gnss::GnssEpoch>& epochs,
                                                       const EnuOrigin& origin);

// A log's epochs that can take part (a fix with its covariance C_t, and a
// time where require_time), their fixes in ENU and their SNR readings (whose
// epoch indices refer to usable). The one preparation of every consumer:
// the mappers, shadow matching, the GNSS agent.
struct PreparedLog {
  std::vector<gnss::GnssEpoch> usable;
  std::vector<std::size_t> index;  // into the log's epochs
  std::vector<Eigen::Vector3d> fixes;
  std::vector<SnrReading> readings;
};
PreparedLog PrepareLog(const std::vector<gnss::GnssEpoch>& epochs, const EnuOrigin& origin,
                       const SnrReadingOptions& readings, const FixCovarianceOptions& covariance,
                       bool require_time);

// The incremental log-odds map of the logs' readings from the raw fixes.
LogOddsMap RunLogOddsMapper(const std::vector<ReceiverLog>& logs, const EnuOrigin& origin,
                            const VoxelGrid& grid, const GnssMapperOptions& options);

// The log-odds map as a LoopyBpResult (cells and P(m = 1); no particles),
// for EvaluateOccupancy.
LoopyBpResult AsBpResult(const LogOddsMap& map);

// Where an epoch's particles are drawn instead of from its fix and C_t: a
// position (ENU) and a horizontal covariance, keyed by (log, epoch of that
// log). The alternating mapper's later rounds (alternating_mapper.h).
struct ParticleCentre {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  Eigen::Matrix2d covariance = Eigen::Matrix2d::Identity();
};
using ParticleCentres = std::map<std::pair<std::size_t, std::size_t>, ParticleCentre>;

// Runs the mapper over the logs on the given grid (options.bp.on_iteration
// reports progress). With centres, the epochs found there draw their K
// particles about the given position and covariance; result.raw stays the
// fixes.
GnssMapperResult RunGnssMapper(const std::vector<ReceiverLog>& logs, const EnuOrigin& origin,
                               const VoxelGrid& grid, const GnssMapperOptions& options,
                               const ParticleCentres* centres = nullptr);

// The prior P(m = 1) of a cell under GnssMapperOptions::prior_top: `floor`
// in the ground layer, `top` in the top layer, linear in the layer between,
// floor + (top - floor) iz / (nz - 1) (floor where nz = 1). The ground layer
// keeps the flat prior on purpose: the receivers stand in it, and how its
// cells come out hardly depends on the layers above. Both in (0, 1).
double HeightPrior(const VoxelGrid& grid, std::int64_t cell, double floor, double top);

// The map priors beyond the paper on a grid, into bp: with prior_top, every
// cell not in bp.prior_map gets HeightPrior(grid, cell, bp.prior_occupied,
// *prior_top) there; with bp.neighbour_coupling > 0 and no pairs given, the
// grid's FaceNeighbourPairs. The one place both mappers (RunGnssMapper, the
// merger's JointOccupancyMapper) set them.
void ApplyMapPriors(const VoxelGrid& grid, const std::optional<double>& prior_top,
                    LoopyBpOptions& bp);

// Map quality against the truth over the cells some ray crossed.
struct LayerAccuracy {
  int layer = 0;                                           // z index; -1 for all layers together
  std::int64_t open_observed = 0, open_right = 0;          // truth open, P < 0.5
  std::int64_t occupied_observed = 0, occupied_right = 0;  // truth occupied, P >= 0.5
  // Cells, of either truth, within kNearHalf of the decision at 0.5: how many
  // decisions a small shift of the beliefs would flip (the paper's "gray
  // zones").
  static constexpr double kNearHalf = 0.05;
  std::int64_t near_half = 0;
  // Of the open cells, those above an obstacle: a truth-occupied cell lies
  // below them in their column (the air over roofs and trees, which every
  // ray a building blocks on its way up also crosses after the roof).
  std::int64_t open_above_obstacle_observed = 0, open_above_obstacle_right = 0;
  // Of the open cells, those in line of sight of a receiver (when
  // EvaluateOccupancy is given LineOfSightCells): some true signal path
  // crossed them before any obstacle, so a reading could show them empty.
  std::int64_t open_in_sight_observed = 0, open_in_sight_right = 0;
  double auc = 0.5;  // area under the ROC curve of P against the truth (0.5 if one class is empty)
  double OpenRate() const {
    return open_observed ? double(open_right) / double(open_observed) : 0.0;
  }
  double OccupiedRate() const {
    return occupied_observed ? double(occupied_right) / double(occupied_observed) : 0.0;
  }
  double OpenAboveObstacleRate() const {
    return open_above_obstacle_observed
               ? double(open_above_obstacle_right) / double(open_above_obstacle_observed)
               : 0.0;
  }
  double OpenInSightRate() const {
    return open_in_sight_observed ? double(open_in_sight_right) / double(open_in_sight_observed)
                                  : 0.0;
  }
  double OpenOutOfSightRate() const {
    const std::int64_t n = open_observed - open_in_sight_observed;
    return n ? double(open_right - open_in_sight_right) / double(n) : 0.0;
  }
  double OpenElsewhereRate() const {
    const std::int64_t n = open_observed - open_above_obstacle_observed;
    return n ? double(open_right - open_above_obstacle_right) / double(n) : 0.0;
  }
};
// One entry per layer with observed cells (ascending z), then the total.
// With line_of_sight (LineOfSightCells of the scene on this grid), the
// open_in_sight counts too.
std::vector<LayerAccuracy> EvaluateOccupancy(
    const VoxelGrid& grid, const LoopyBpResult& bp,
    const absl::flat_hash_set<std::int64_t>& occupied,
    const absl::flat_hash_set<std::int64_t>* line_of_sight = nullptr);

// Mean horizontal distance between estimates and the truth.
double MeanHorizontalError(const std::vector<Eigen::Vector3d>& estimates,
                           const std::vector<Eigen::Vector3d>& truth);

}  // namespace fleetmap::occupancy

#endif  // FLEETMAP_CORE_OCCUPANCY_GNSS_MAPPER_H_

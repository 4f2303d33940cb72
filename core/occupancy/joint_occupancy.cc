#include "core/occupancy/joint_occupancy.h"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

#include "core/occupancy/gnss_mapper.h"
#include "core/occupancy/log_odds_map.h"
#include "core/occupancy/particles.h"
#include "core/occupancy/voxel_grid.h"

namespace fleetmap::occupancy {

Status GnssReadingsBatch::Validate() const {
  const std::string who = fmt::format("GNSS readings of {} revision {}", agent_id, revision);
  if (agent_id.empty()) return Error(who + ": agent_id is empty");
  if (frame_id.empty()) return Error(who + ": frame_id is empty");
  for (std::size_t i = 0; i < fixes.size(); ++i) {
    const Fix& f = fixes[i];
    if (!f.position.allFinite()) {
      return Error(fmt::format("{}: fixes[{}].position is not finite", who, i));
    }
    const Eigen::Matrix2d& c = f.covariance;
    if (!c.allFinite() || c(0, 1) != c(1, 0) || c(0, 0) <= 0.0 ||
        c(0, 0) * c(1, 1) - c(0, 1) * c(1, 0) <= 0.0) {
      return Error(fmt::format(
          "{}: fixes[{}].covariance [{}, {}; {}, {}] is not symmetric positive definite", who, i,
          c(0, 0), c(0, 1), c(1, 0), c(1, 1)));
    }
  }
  for (std::size_t i = 0; i < readings.size(); ++i) {
    const Reading& r = readings[i];
    if (r.fix >= fixes.size()) {
      return Error(fmt::format("{}: readings[{}].fix {} is not one of the {} fixes", who, i, r.fix,
                               fixes.size()));
    }
    if (!(r.elevation_deg >= 0.0 && r.elevation_deg <= 90.0) || !std::isfinite(r.azimuth_deg)) {
      return Error(fmt::format("{}: readings[{}]: elevation {} / azimuth {} degrees", who, i,
                               r.elevation_deg, r.azimuth_deg));
    }
    if (!std::isfinite(r.f_los) || !std::isfinite(r.f_nlos) || r.f_los < 0.0 || r.f_nlos < 0.0 ||
        r.f_los + r.f_nlos <= 0.0) {
      return Error(fmt::format("{}: readings[{}]: likelihoods f_los {} and f_nlos {}", who, i,
                               r.f_los, r.f_nlos));
    }
  }
  return {};
}

GnssReadingsBatch ReadingsBatch(const PreparedLog& log, std::size_t epochs,
                                const FixCovarianceOptions& covariance) {
  GnssReadingsBatch batch;
  epochs = std::min(epochs, log.usable.size());
  for (std::size_t t = 0; t < epochs; ++t) {
    // PrepareLog kept only epochs with a covariance.
    batch.fixes.push_back({log.fixes[t], *FixCovariance(log.usable[t], covariance)});
  }
  for (const SnrReading& r : log.readings) {
    if (r.epoch >= epochs) break;  // readings are in epoch order
    batch.readings.push_back(
        {static_cast<std::uint32_t>(r.epoch), r.elevation_deg, r.azimuth_deg, r.f_los, r.f_nlos});
  }
  return batch;
}

JointOccupancyMapper::JointOccupancyMapper(std::string merger_id, JointOccupancyOptions options)
    : merger_id_(std::move(merger_id)), options_(std::move(options)) {
  FLEETMAP_CHECK(options_.particles_per_fix >= 1, "K must be >= 1");
  FLEETMAP_CHECK(options_.cell_m > 0.0 && options_.map_height_m > 0.0, "grid sizes must be > 0");
}

Result<bool> JointOccupancyMapper::Submit(GnssReadingsBatch batch) {
  if (Status s = batch.Validate(); !s) return Error(s.error());
  for (const auto& [id, held] : latest_) {
    if (id != batch.agent_id && held.frame_id != batch.frame_id) {
      return Error(fmt::format("GNSS readings of {}: frame {} is not {}'s frame {}", batch.agent_id,
                               batch.frame_id, id, held.frame_id));
    }
  }
  const auto it = latest_.find(batch.agent_id);
  if (it != latest_.end() && it->second.revision >= batch.revision) return false;
  latest_[batch.agent_id] = std::move(batch);
  return true;
}

std::vector<std::pair<std::string, std::uint64_t>> JointOccupancyMapper::agents() const {
  std::vector<std::pair<std::string, std::uint64_t>> out;
  for (const auto& [id, b] : latest_) out.emplace_back(id, b.revision);
  return out;
}

Result<JointOccupancyRun> JointOccupancyMapper::Run() {
  // Fixes of all agents, in agent id order, and the grid around them.
  std::vector<std::vector<Eigen::Vector3d>> particles;
  std::vector<SnrFactor> factors;
  std::vector<Eigen::Vector3d> directions;
  std::vector<Eigen::Vector3d> positions;
  std::string frame;
  for (const auto& [id, batch] : latest_) {
    if (batch.readings.empty()) continue;
    frame = batch.frame_id;
    const int first = static_cast<int>(particles.size());
    for (const GnssReadingsBatch::Fix& f : batch.fixes) {
      positions.push_back(f.position);
      particles.push_back(
          SobolGaussianParticles(f.position, f.covariance, options_.particles_per_fix));
    }
    for (const GnssReadingsBatch::Reading& r : batch.readings) {
      factors.push_back({first + static_cast<int>(r.fix), r.f_los, r.f_nlos, {}, {}});
      directions.push_back(SatelliteDirection(r.elevation_deg, r.azimuth_deg));
    }
  }
  if (factors.empty()) return Error("joint occupancy: no agent has a reading yet");
  double ground = positions.front().z();
  for (const Eigen::Vector3d& p : positions) ground = std::min(ground, p.z());
  const VoxelGrid grid = LatticeGridAroundFixes(positions, ground - options_.antenna_height_m,
                                                options_.cell_m, options_.map_height_m);
  TraceFactorRays(grid, particles, directions, factors, options_.bp.num_threads);

  LoopyBpOptions bp = options_.bp;
  ApplyMapPriors(grid, options_.prior_top, bp);
  JointOccupancyRun run;
  if (options_.warm_start && last_) {
    // The last result's beliefs, on this run's grid (it grows with the fixes).
    const VoxelKey offset = LatticeOffset(grid);
    for (std::size_t i = 0; i < last_->keys.size(); ++i) {
      const Eigen::Vector3i c(last_->keys[i].ix - offset.ix, last_->keys[i].iy - offset.iy,
                              last_->keys[i].iz - offset.iz);
      if (!grid.Contains(c)) continue;
      bp.initial_beliefs[grid.Index(c.x(), c.y(), c.z())] =
          ProbabilityOfLogOdds(last_->log_odds[i]);
    }
    run.warm_started = !bp.initial_beliefs.empty();
  }
  std::vector<int> num_particles(particles.size(), options_.particles_per_fix);
  const LoopyBpResult result = RunLoopyBp(num_particles, factors, bp);
  run.map = ToSparse(grid, result.cells, result.p_occupied, bp.prior_occupied);
  run.map.agent_id = merger_id_;
  run.map.frame_id = frame;
  run.map.revision = ++revision_;
  run.iterations = result.iterations;
  run.converged = result.converged;
  run.residual = result.residual;
  run.readings = factors.size();
  run.fixes = particles.size();
  last_ = run.map;
  return run;
}

}  // namespace fleetmap::occupancy

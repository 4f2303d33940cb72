#include "core/occupancy/gnss_mapper.h"

#include <omp.h>

#include <GeographicLib/LocalCartesian.hpp>
#include <algorithm>
#include <cmath>
#include <numeric>

#include "core/common/result.h"

namespace fleetmap::occupancy {

Eigen::Vector3d EnuToGeodetic(const EnuOrigin& origin, const Eigen::Vector3d& enu) {
  const GeographicLib::LocalCartesian frame(origin.latitude_deg, origin.longitude_deg,
                                            origin.height_m);
  Eigen::Vector3d out;
  frame.Reverse(enu.x(), enu.y(), enu.z(), out.x(), out.y(), out.z());
  return out;
}

std::vector<std::optional<Eigen::Vector3d>> FixesInEnu(const std::vector<gnss::GnssEpoch>& epochs,
                                                       const EnuOrigin& origin) {
  const GeographicLib::LocalCartesian enu(origin.latitude_deg, origin.longitude_deg,
                                          origin.height_m);
  std::vector<std::optional<Eigen::Vector3d>> out;
  out.reserve(epochs.size());
  for (const gnss::GnssEpoch& e : epochs) {
    if (!e.fix) {
      out.emplace_back();
      continue;
    }
    double h = origin.height_m;
    if (e.fix->altitude_ellipsoid_m) {
      h = *e.fix->altitude_ellipsoid_m;
    } else if (e.fix->altitude_msl_m) {
      h = *e.fix->altitude_msl_m + e.fix->geoid_separation_m.value_or(0.0);
    }
    double x = 0.0, y = 0.0, z = 0.0;
    enu.Forward(e.fix->latitude_deg, e.fix->longitude_deg, h, x, y, z);
    out.emplace_back(Eigen::Vector3d(x, y, z));
  }
  return out;
}

PreparedLog PrepareLog(const std::vector<gnss::GnssEpoch>& epochs, const EnuOrigin& origin,
                       const SnrReadingOptions& readings, const FixCovarianceOptions& covariance,
                       bool require_time) {
  PreparedLog p;
  const auto fixes = FixesInEnu(epochs, origin);
  for (std::size_t t = 0; t < epochs.size(); ++t) {
    if (!fixes[t] || !FixCovariance(epochs[t], covariance)) continue;
    if (require_time && !epochs[t].UnixTime()) continue;
    p.usable.push_back(epochs[t]);
    p.index.push_back(t);
    p.fixes.push_back(*fixes[t]);
  }
  p.readings = BuildSnrReadings(p.usable, readings);
  return p;
}

namespace {

PreparedLog Prepare(const ReceiverLog& log, const EnuOrigin& origin,
                    const GnssMapperOptions& options) {
  return PrepareLog(log.epochs, origin, options.readings, options.covariance,
                    /*require_time=*/false);
}

void AddReadings(const PreparedLog& p, LogOddsMap& map) {
  for (const SnrReading& r : p.readings) {
    map.AddReading(p.fixes[r.epoch], r.elevation_deg, r.azimuth_deg, r.f_los, r.f_nlos);
  }
}

}  // namespace

LogOddsMap RunLogOddsMapper(const std::vector<ReceiverLog>& logs, const EnuOrigin& origin,
                            const VoxelGrid& grid, const GnssMapperOptions& options) {
  LogOddsMap map(grid, options.log_odds);
  for (const ReceiverLog& log : logs) AddReadings(Prepare(log, origin, options), map);
  return map;
}

LoopyBpResult AsBpResult(const LogOddsMap& map) {
  LoopyBpResult r;
  r.cells = map.ObservedCells();
  for (const std::int64_t c : r.cells) r.p_occupied.push_back(map.Probability(c));
  r.converged = true;
  return r;
}

void TraceFactorRays(const VoxelGrid& grid,
                     const std::vector<std::vector<Eigen::Vector3d>>& particles,
                     const std::vector<Eigen::Vector3d>& directions,
                     std::vector<SnrFactor>& factors, int num_threads) {
  FLEETMAP_CHECK(directions.size() == factors.size(), "TraceFactorRays: one direction per factor");
  FLEETMAP_CHECK(num_threads >= 0, "num_threads must be >= 0");
  for (const SnrFactor& f : factors) {
    FLEETMAP_CHECK(f.epoch >= 0 && static_cast<std::size_t>(f.epoch) < particles.size(),
                   "TraceFactorRays: factor epoch out of range");
  }
  const int threads = num_threads > 0 ? num_threads : omp_get_max_threads();
#pragma omp parallel num_threads(threads)
  {
    SnrFactor traced;  // traced here, then copied: one allocation per array
#pragma omp for schedule(dynamic, 64)
    for (std::size_t i = 0; i < factors.size(); ++i) {
      const auto& xs = particles[static_cast<std::size_t>(factors[i].epoch)];
      traced.cells.clear();
      traced.ray_end.clear();
      for (const Eigen::Vector3d& x : xs) {
        grid.TraceRay(x, directions[i], traced.cells);
        traced.ray_end.push_back(static_cast<std::uint32_t>(traced.cells.size()));
      }
      factors[i].cells.assign(traced.cells.begin(), traced.cells.end());
      factors[i].ray_end.assign(traced.ray_end.begin(), traced.ray_end.end());
    }
  }
}

double HeightPrior(const VoxelGrid& grid, std::int64_t cell, double floor, double top) {
  FLEETMAP_CHECK(floor > 0.0 && floor < 1.0 && top > 0.0 && top < 1.0,
                 "HeightPrior: the priors must be in (0, 1)");
  if (grid.nz() == 1) return floor;
  const double layer = static_cast<double>(grid.Coordinates(cell).z()) / (grid.nz() - 1);
  return floor + (top - floor) * layer;
}

void ApplyMapPriors(const VoxelGrid& grid, const std::optional<double>& prior_top,
                    LoopyBpOptions& bp) {
  if (bp.neighbour_coupling > 0.0 && bp.neighbour_pairs.empty()) {
    bp.neighbour_pairs = FaceNeighbourPairs(grid);
  }
  if (!prior_top) return;
  bp.prior_map.reserve(static_cast<std::size_t>(grid.num_cells()) + bp.prior_map.size());
  for (std::int64_t c = 0; c < grid.num_cells(); ++c) {
    bp.prior_map.emplace(c, HeightPrior(grid, c, bp.prior_occupied, *prior_top));
  }
}

GnssMapperResult RunGnssMapper(const std::vector<ReceiverLog>& logs, const EnuOrigin& origin,
                               const VoxelGrid& grid, const GnssMapperOptions& options,
                               const ParticleCentres* centres) {
  FLEETMAP_CHECK(options.particles_per_fix >= 1, "K must be >= 1");
  GnssMapperResult result;
  std::vector<int> num_particles;
  std::vector<std::vector<Eigen::Vector3d>> particles;
  std::vector<SnrFactor> factors;
  std::vector<Eigen::Vector3d> directions;  // per factor, towards its satellite
  // The hot start's log-odds map, from the same prepared logs.
  std::optional<LogOddsMap> prior;
  if (options.hot_start_from_log_odds) prior.emplace(grid, options.log_odds);
  for (std::size_t l = 0; l < logs.size(); ++l) {
    const PreparedLog p = Prepare(logs[l], origin, options);
    if (prior) AddReadings(p, *prior);
    result.num_readings += p.readings.size();
    const int first = static_cast<int>(num_particles.size());
    for (std::size_t u = 0; u < p.usable.size(); ++u) {
      result.raw.push_back(p.fixes[u]);
      result.log_of.push_back(l);
      result.epoch_of.push_back(p.index[u]);
      const ParticleCentre* centre = nullptr;
      if (centres) {
        const auto it = centres->find({l, p.index[u]});
        if (it != centres->end()) centre = &it->second;
      }
      particles.push_back(centre ? SobolGaussianParticles(centre->position, centre->covariance,
                                                          options.particles_per_fix)
                                 : SobolGaussianParticles(
                                       p.fixes[u], *FixCovariance(p.usable[u], options.covariance),
                                       options.particles_per_fix));
      num_particles.push_back(options.particles_per_fix);
    }
    for (const SnrReading& r : p.readings) {
      factors.push_back({first + static_cast<int>(r.epoch), r.f_los, r.f_nlos, {}, {}});
      directions.push_back(SatelliteDirection(r.elevation_deg, r.azimuth_deg));
    }
  }
  TraceFactorRays(grid, particles, directions, factors, options.bp.num_threads);
  LoopyBpOptions bp = options.bp;
  ApplyMapPriors(grid, options.prior_top, bp);
  if (prior) {
    for (const std::int64_t c : prior->ObservedCells()) {
      bp.prior_map[c] =
          std::clamp(prior->Probability(c), options.hot_start_min, 1.0 - options.hot_start_min);
    }
  }
  result.bp = RunLoopyBp(num_particles, factors, bp);
  for (std::size_t t = 0; t < particles.size(); ++t) {
    result.corrected.push_back(EstimatePosition(particles[t], result.bp.particle_weights[t]));
  }
  return result;
}

namespace {

// Area under the ROC curve (Mann-Whitney U with ties counted half).
double Auc(std::vector<std::pair<double, bool>> scored) {
  std::sort(scored.begin(), scored.end());
  double positives = 0, negatives = 0, rank_sum = 0;
  for (std::size_t i = 0; i < scored.size();) {
    std::size_t j = i;
    while (j < scored.size() && scored[j].first == scored[i].first) ++j;
    const double mid_rank = (static_cast<double>(i) + static_cast<double>(j) + 1.0) / 2.0;
    for (std::size_t k = i; k < j; ++k) {
      if (scored[k].second) {
        positives += 1;
        rank_sum += mid_rank;
      } else {
        negatives += 1;
      }
    }
    i = j;
  }
  if (positives == 0 || negatives == 0) return 0.5;
  return (rank_sum - positives * (positives + 1) / 2.0) / (positives * negatives);
}

}  // namespace

std::vector<LayerAccuracy> EvaluateOccupancy(
    const VoxelGrid& grid, const LoopyBpResult& bp,
    const absl::flat_hash_set<std::int64_t>& occupied,
    const absl::flat_hash_set<std::int64_t>* line_of_sight) {
  std::vector<LayerAccuracy> layers(static_cast<std::size_t>(grid.nz()));
  std::vector<std::vector<std::pair<double, bool>>> scored(layers.size());
  LayerAccuracy total;
  total.layer = -1;
  std::vector<std::pair<double, bool>> all;
  for (std::size_t i = 0; i < bp.cells.size(); ++i) {
    const Eigen::Vector3i c = grid.Coordinates(bp.cells[i]);
    const int z = c.z();
    const bool truth = occupied.contains(bp.cells[i]);
    const double p = bp.p_occupied[i];
    bool above_obstacle = false;
    for (int below = 0; !truth && !above_obstacle && below < z; ++below) {
      above_obstacle = occupied.contains(grid.Index(c.x(), c.y(), below));
    }
    const bool in_sight = line_of_sight != nullptr && line_of_sight->contains(bp.cells[i]);
    for (LayerAccuracy* a : {&layers[static_cast<std::size_t>(z)], &total}) {
      a->near_half += std::abs(p - 0.5) < LayerAccuracy::kNearHalf;
      if (truth) {
        ++a->occupied_observed;
        a->occupied_right += p >= 0.5;
      } else {
        ++a->open_observed;
        a->open_right += p < 0.5;
        a->open_above_obstacle_observed += above_obstacle;
        a->open_above_obstacle_right += above_obstacle && p < 0.5;
        a->open_in_sight_observed += in_sight;
        a->open_in_sight_right += in_sight && p < 0.5;
      }
    }
    scored[static_cast<std::size_t>(z)].emplace_back(p, truth);
    all.emplace_back(p, truth);
  }
  std::vector<LayerAccuracy> out;
  for (std::size_t z = 0; z < layers.size(); ++z) {
    if (layers[z].open_observed + layers[z].occupied_observed == 0) continue;
    layers[z].layer = static_cast<int>(z);
    layers[z].auc = Auc(std::move(scored[z]));
    out.push_back(layers[z]);
  }
  total.auc = Auc(std::move(all));
  out.push_back(total);
  return out;
}

double MeanHorizontalError(const std::vector<Eigen::Vector3d>& estimates,
                           const std::vector<Eigen::Vector3d>& truth) {
  FLEETMAP_CHECK(estimates.size() == truth.size(), "estimates and truth differ in length");
  if (estimates.empty()) return 0.0;
  double sum = 0.0;
  for (std::size_t i = 0; i < estimates.size(); ++i) {
    sum += (estimates[i] - truth[i]).head<2>().norm();
  }
  return sum / static_cast<double>(estimates.size());
}

}  // namespace fleetmap::occupancy

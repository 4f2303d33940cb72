#include "core/occupancy/log_odds_map.h"

#include <algorithm>
#include <cmath>

#include "core/common/result.h"

namespace fleetmap::occupancy {
namespace {

double Logit(double p) { return std::log(p) - std::log1p(-p); }

}  // namespace

LogOddsMap::LogOddsMap(const VoxelGrid& grid, const LogOddsOptions& options)
    : grid_(grid), options_(options), prior_log_odds_(Logit(options.prior_occupied)) {
  FLEETMAP_CHECK(options.prior_occupied > 0.0 && options.prior_occupied < 1.0,
                 "prior_occupied must be in (0, 1)");
}

void LogOddsMap::AddReading(const Eigen::Vector3d& receiver, double elevation_deg,
                            double azimuth_deg, double f_los, double f_nlos) {
  ray_.clear();
  grid_.TraceRay(receiver, SatelliteDirection(elevation_deg, azimuth_deg), ray_);
  if (ray_.empty()) return;
  ++num_readings_;
  const double p0 = options_.prior_occupied;
  // (1 - p0)^n: the prior chance that the ray is clear.
  const double clear = std::exp(static_cast<double>(ray_.size()) * std::log1p(-p0));
  const double blocked = 1.0 - clear;
  const double p_nlos = f_nlos * blocked / (f_los * clear + f_nlos * blocked);
  const double p_cell = std::clamp(p_nlos * p0 / blocked, 1e-12, 1.0 - 1e-12);
  const double delta = Logit(p_cell) - prior_log_odds_;
  for (const std::int64_t c : ray_) {
    double& l = log_odds_[c];
    l = std::clamp(l + delta, -options_.clamp_log_odds, options_.clamp_log_odds);
  }
}

double LogOddsMap::Probability(std::int64_t cell) const {
  const auto it = log_odds_.find(cell);
  const double l = prior_log_odds_ + (it == log_odds_.end() ? 0.0 : it->second);
  return ProbabilityOfLogOdds(l);
}

std::vector<std::int64_t> LogOddsMap::ObservedCells() const {
  std::vector<std::int64_t> cells;
  cells.reserve(log_odds_.size());
  for (const auto& [cell, l] : log_odds_) cells.push_back(cell);
  std::sort(cells.begin(), cells.end());
  return cells;
}

}  // namespace fleetmap::occupancy

#include "core/occupancy/alternating_mapper.h"

#include <map>
#include <utility>

#include "core/common/result.h"

namespace fleetmap::occupancy {

OccupancyLookup FrozenMap(const LoopyBpResult& bp, double unobserved_p) {
  return [&bp, unobserved_p](std::int64_t cell) {
    const double p = bp.Occupancy(cell);
    return p < 0.0 ? unobserved_p : p;
  };
}

AlternatingMapperResult RunAlternatingMapper(const std::vector<ReceiverLog>& logs,
                                             const EnuOrigin& origin, const VoxelGrid& grid,
                                             const GnssMapperOptions& options,
                                             const AlternatingMapperOptions& alternating,
                                             const GnssMapperResult* first) {
  FLEETMAP_CHECK(alternating.rounds >= 0, "rounds must be >= 0");
  FLEETMAP_CHECK(alternating.sigma_floor_m >= 0.0, "sigma_floor_m must be >= 0");
  ShadowMatchingOptions shadow = alternating.shadow;
  shadow.readings = options.readings;
  shadow.covariance = options.covariance;
  AlternatingMapperResult result;
  result.maps.push_back(first ? *first : RunGnssMapper(logs, origin, grid, options));
  for (int round = 1; round <= alternating.rounds; ++round) {
    const GnssMapperResult& last = result.maps.back();
    // Every receiver against the last map, frozen.
    std::map<std::pair<std::size_t, std::size_t>, PositionEstimate> filtered_at;
    const OccupancyLookup frozen = FrozenMap(last.bp, alternating.unobserved_p);
    for (std::size_t l = 0; l < logs.size(); ++l) {
      const ShadowMatchingResult sm = ShadowMatch(logs[l].epochs, origin, grid, frozen, shadow);
      for (std::size_t i = 0; i < sm.positions.size(); ++i) {
        filtered_at[{l, sm.epoch_of[i]}] = sm.positions[i];
      }
    }
    std::vector<PositionEstimate> filtered;
    ParticleCentres centres;
    const Eigen::Matrix2d floor =
        alternating.sigma_floor_m * alternating.sigma_floor_m * Eigen::Matrix2d::Identity();
    for (std::size_t i = 0; i < last.raw.size(); ++i) {
      const auto it = filtered_at.find({last.log_of[i], last.epoch_of[i]});
      filtered.push_back(it != filtered_at.end() ? it->second : last.corrected[i]);
      if (it == filtered_at.end()) continue;
      // Height stays the fix's, as the particles of every round.
      Eigen::Vector3d position = last.raw[i];
      position.head<2>() = it->second.mean.head<2>();
      centres[{last.log_of[i], last.epoch_of[i]}] = {
          position, it->second.covariance.topLeftCorner<2, 2>() + floor};
    }
    result.filtered.push_back(std::move(filtered));
    result.maps.push_back(RunGnssMapper(logs, origin, grid, options, &centres));
  }
  return result;
}

}  // namespace fleetmap::occupancy

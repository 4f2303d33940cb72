#include "core/matching/map_combiner.h"

#include <algorithm>
#include <cmath>
#include <map>

#include <Eigen/LU>

#include "core/common/result.h"

namespace fleetmap {

std::vector<Particle> ThinParticles(std::span<const Particle> particles, double grid_m) {
  FLEETMAP_CHECK(grid_m > 0.0, "grid must be > 0");
  struct Accumulator {
    double weight = 0.0;
    Eigen::Vector2d weighted_sum = Eigen::Vector2d::Zero();
  };
  std::map<std::pair<std::int64_t, std::int64_t>, Accumulator> cells;
  for (const Particle& p : particles) {
    const auto key = std::make_pair(static_cast<std::int64_t>(std::floor(p.position.x() / grid_m)),
                                    static_cast<std::int64_t>(std::floor(p.position.y() / grid_m)));
    Accumulator& acc = cells[key];
    acc.weight += p.weight;
    acc.weighted_sum += p.weight * p.position;
  }
  std::vector<Particle> thinned;
  thinned.reserve(cells.size());
  for (const auto& [key, acc] : cells) {
    if (acc.weight <= 0.0) continue;
    thinned.push_back({acc.weighted_sum / acc.weight, acc.weight});
  }
  return thinned;
}

Transmitter MergeTransmitters(const Transmitter& a, const Transmitter& b, double particle_grid_m) {
  Transmitter merged = a;
  if (merged.kind == TransmitterKind::kUnknown) merged.kind = b.kind;
  if (!merged.clock_offset_m) merged.clock_offset_m = b.clock_offset_m;

  if (!a.particles.empty() && !b.particles.empty()) {
    double wa = 0.0, wb = 0.0;
    for (const Particle& p : a.particles) wa += p.weight;
    for (const Particle& p : b.particles) wb += p.weight;
    std::vector<Particle> united;
    united.reserve(a.particles.size() + b.particles.size());
    for (const Particle& p : a.particles) united.push_back({p.position, 0.5 * p.weight / wa});
    for (const Particle& p : b.particles) united.push_back({p.position, 0.5 * p.weight / wb});
    merged.particles = ThinParticles(united, particle_grid_m);
    SummarizeCloud(merged);
    return merged;
  }

  // Product of the two Gaussians in covariance form, which stays defined when
  // one covariance is singular (a perfectly known position).
  merged.particles.clear();
  const Eigen::Matrix2d sum = a.covariance + b.covariance;
  if (std::abs(sum.determinant()) <= 1e-18) {
    merged.position = 0.5 * (a.position + b.position);
    merged.covariance = 0.25 * sum;
    return merged;
  }
  const Eigen::Matrix2d gain = a.covariance * sum.inverse();
  merged.position = a.position + gain * (b.position - a.position);
  merged.covariance = a.covariance - gain * a.covariance;
  merged.covariance = 0.5 * (merged.covariance + merged.covariance.transpose());
  return merged;
}

absl::flat_hash_map<TransmitterId, TransmitterId> CombinedIdsFromPrior(
    const HybridMap& user, const HybridMap& prior, std::span<const Association> associations) {
  absl::flat_hash_map<TransmitterId, TransmitterId> combined_from_prior;
  for (const Association& a : associations) {
    FLEETMAP_CHECK(user.FindTransmitter(a.user_id) != nullptr,
                   "association names unknown user transmitter " + std::to_string(a.user_id));
    combined_from_prior[a.prior_id] = a.user_id;
  }
  std::vector<TransmitterId> prior_ids;
  for (const Transmitter& t : prior.transmitters) prior_ids.push_back(t.id);
  std::sort(prior_ids.begin(), prior_ids.end());
  TransmitterId next_id = user.NextFreeId();
  for (const TransmitterId id : prior_ids) {
    if (!combined_from_prior.contains(id)) combined_from_prior[id] = next_id++;
  }
  return combined_from_prior;
}

HybridMap CombineMaps(const HybridMap& user, const HybridMap& prior, const Rigid2d& user_from_prior,
                      std::span<const Association> associations, double particle_grid_m) {
  FLEETMAP_CHECK(user.visibility.hex_side_m() == prior.visibility.hex_side_m(),
                 "maps of different hex sizes");
  HybridMap combined{
      user.frame_id,     user.agent_id,
      user.revision,     std::max(user.creation_time_unix_ns, prior.creation_time_unix_ns),
      user.transmitters, user.visibility};

  const absl::flat_hash_map<TransmitterId, TransmitterId> combined_from_prior =
      CombinedIdsFromPrior(user, prior, associations);
  std::vector<Transmitter> prior_sorted = prior.transmitters;
  std::sort(prior_sorted.begin(), prior_sorted.end(),
            [](const Transmitter& x, const Transmitter& y) { return x.id < y.id; });
  for (const Transmitter& t : prior_sorted) {
    const Transmitter moved = TransformTransmitter(t, user_from_prior);
    const TransmitterId id = combined_from_prior.at(t.id);
    const auto target = std::find_if(combined.transmitters.begin(), combined.transmitters.end(),
                                     [&](const Transmitter& u) { return u.id == id; });
    if (target != combined.transmitters.end()) {  // associated: ids above the user's are new
      *target = MergeTransmitters(*target, moved, particle_grid_m);
    } else {
      Transmitter added = moved;
      added.id = id;
      combined.transmitters.push_back(std::move(added));
    }
  }

  combined.visibility.AddMap(
      TransformAndRename(prior.visibility, user_from_prior, combined_from_prior));
  return combined;
}

}  // namespace fleetmap

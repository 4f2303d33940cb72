#include "core/visibility/ray_inference.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <optional>
#include <utility>
#include <vector>

#include <absl/container/flat_hash_map.h>
#include <absl/container/flat_hash_set.h>

#include "core/hexgrid/cell_mover.h"
#include "core/visibility/visibility_metric.h"

namespace fleetmap {
namespace {

constexpr std::uint8_t kSeenVote = 1;
constexpr std::uint8_t kNotSeenVote = 2;

// InferAlongRays, with the visits only if keep_visits (RayInference drops
// them: they are WithInferredOncePerVisit's alone).
RayInferenceResult Infer(const VisibilityMap& map, std::span<const Transmitter> transmitters,
                         const RayInferenceOptions& options, bool keep_visits) {
  RayInferenceResult result{VisibilityMap(map.hex_side_m()), {}};
  const double reach_m = options.reach_m;
  if (!(reach_m > 0.0)) return result;
  const HexGrid& grid = map.grid();
  const double step = map.hex_side_m() / 4.0;
  const FixedRatio seen_from = ToFixedRatio(1.0 - options.h_threshold);
  const FixedRatio not_seen_to = ToFixedRatio(options.h_threshold);
  // Votes per (cell key, transmitter), ordered by first vote (deterministic).
  absl::flat_hash_map<std::pair<std::uint64_t, TransmitterId>, std::size_t> vote_index;
  std::vector<std::pair<std::pair<std::uint64_t, TransmitterId>, std::uint8_t>> votes;
  // Per visit, the indices into votes of the hexagons its ray reached.
  std::vector<std::vector<std::size_t>> reached;
  for (const Transmitter& t : transmitters) {
    if (!IsReliable(t, options.reliable_max_std_m)) continue;
    for (const VisibilityMap::Cell& cell : map.cells()) {
      const TxCounters* counters = nullptr;
      for (const TxCounters& c : cell.counters) {
        if (c.id == t.id) counters = &c;
      }
      if (counters == nullptr) continue;
      const FixedRatio h = FixedHexRatio(counters->seen, counters->not_seen);
      if (h == kNoEvidence) continue;
      const bool seen = h >= seen_from;
      if (!seen && h > not_seen_to) continue;  // neither clearly seen nor clearly not
      if (!seen && options.seen_only) continue;
      if (seen && options.not_seen_only) continue;
      const Eigen::Vector2d centre = grid.CellCenter(cell.cell);
      const Eigen::Vector2d offset = centre - t.position;
      const double range = offset.norm();
      if (range <= 0.0) continue;
      const Eigen::Vector2d direction = offset / range;
      // Seen: back towards the transmitter (not past it); not seen: away.
      const double sign = seen ? -1.0 : 1.0;
      const double limit = seen ? std::min(reach_m, range) : reach_m;
      std::vector<std::size_t> ray;
      // Steps of a quarter side cross each hexagon several times in a row;
      // a straight ray never comes back into a hexagon it left.
      HexCell previous = cell.cell;
      for (double s = step; s <= limit; s += step) {
        const HexCell crossed = grid.PointToCell(centre + sign * s * direction);
        if (crossed == previous) continue;
        previous = crossed;
        if (map.Counter(crossed, t.id).has_value()) continue;  // its own counters stand
        const auto key = std::pair(CellKey(crossed), t.id);
        const auto [it, added] = vote_index.emplace(key, votes.size());
        if (added) votes.emplace_back(key, 0);
        votes[it->second].second |= seen ? kSeenVote : kNotSeenVote;
        if (keep_visits) ray.push_back(it->second);
      }
      if (ray.empty()) continue;
      result.visits.push_back({cell.cell, t.id, {}});
      reached.push_back(std::move(ray));
    }
  }
  const auto agreed = [&votes](std::size_t v) {
    return votes[v].second != (kSeenVote | kNotSeenVote);  // disagreeing rays: nothing inferred
  };
  for (std::size_t v = 0; v < votes.size(); ++v) {
    if (!agreed(v)) continue;
    const auto& [key, vote] = votes[v];
    const bool seen = vote == kSeenVote;
    result.inferred.Add(CellFromKey(key.first), key.second, seen ? 1.0 : 0.0, seen ? 0.0 : 1.0);
  }
  std::size_t kept = 0;
  for (std::size_t i = 0; i < result.visits.size(); ++i) {
    RayVisit& visit = result.visits[i];
    for (const std::size_t v : reached[i]) {
      if (agreed(v)) visit.reached.push_back(CellFromKey(votes[v].first.first));
    }
    if (visit.reached.empty()) continue;
    if (kept != i) result.visits[kept] = std::move(visit);  // never onto itself
    ++kept;
  }
  result.visits.resize(kept);
  return result;
}

}  // namespace

RayInferenceResult InferAlongRays(const VisibilityMap& map,
                                  std::span<const Transmitter> transmitters,
                                  const RayInferenceOptions& options) {
  return Infer(map, transmitters, options, /*keep_visits=*/true);
}

VisibilityMap RayInference(const VisibilityMap& map, std::span<const Transmitter> transmitters,
                           const RayInferenceOptions& options) {
  return Infer(map, transmitters, options, /*keep_visits=*/false).inferred;
}

std::vector<RayVisit> TransformRayVisits(std::span<const RayVisit> visits, const HexGrid& grid,
                                         const Rigid2d& target_from_source) {
  const CellMover mover(grid, target_from_source);
  std::vector<RayVisit> out;
  out.reserve(visits.size());
  for (const RayVisit& visit : visits) {
    RayVisit& moved = out.emplace_back();
    moved.source = mover.Land(grid.CellCenter(visit.source));
    moved.id = visit.id;
    for (const HexCell cell : visit.reached) {
      const HexCell landed = mover.Land(grid.CellCenter(cell));
      if (moved.reached.empty() || moved.reached.back() != landed) moved.reached.push_back(landed);
    }
  }
  return out;
}

namespace {

// Whether map holds evidence (W_Y + W_N > 0) for id in cell.
bool Observed(const VisibilityMap& map, HexCell cell, TransmitterId id) {
  const std::optional<TxCounters> c = map.Counter(cell, id);
  return c && c->seen + c->not_seen > 0.0;
}

}  // namespace

VisibilityMap WithInferredWhereOtherObserved(const VisibilityMap& map,
                                             const VisibilityMap& inferred,
                                             const VisibilityMap& other,
                                             std::span<const Association> associations,
                                             bool user_side) {
  VisibilityMap out = map;
  if (inferred.empty()) return out;
  for (const Association& a : associations) {
    const TransmitterId mine = user_side ? a.user_id : a.prior_id;
    const TransmitterId theirs = user_side ? a.prior_id : a.user_id;
    for (const VisibilityMap::Cell& cell : other.cells()) {
      // out: map's own evidence, or this id's counter added for another association
      if (!Observed(other, cell.cell, theirs) || Observed(out, cell.cell, mine)) continue;
      const std::optional<TxCounters> guess = inferred.Counter(cell.cell, mine);
      if (guess) out.Add(cell.cell, mine, guess->seen, guess->not_seen);
    }
  }
  return out;
}

VisibilityMap WithInferredOncePerVisit(const VisibilityMap& map, const VisibilityMap& inferred,
                                       std::span<const RayVisit> visits, const VisibilityMap& other,
                                       std::span<const Association> associations, bool user_side) {
  VisibilityMap out = map;
  if (visits.empty()) return out;
  absl::flat_hash_map<TransmitterId, TransmitterId> theirs_of;  // mine -> the other side's
  for (const Association& a : associations) {
    theirs_of.emplace(user_side ? a.user_id : a.prior_id, user_side ? a.prior_id : a.user_id);
  }
  absl::flat_hash_set<std::pair<std::uint64_t, TransmitterId>> added;
  for (const RayVisit& visit : visits) {
    const auto pair = theirs_of.find(visit.id);
    if (pair == theirs_of.end()) continue;
    const TransmitterId theirs = pair->second;
    if (Observed(other, visit.source, theirs)) continue;  // compared at its own hexagon
    for (const HexCell cell : visit.reached) {
      if (!Observed(other, cell, theirs) || map.Counter(cell, visit.id).has_value()) continue;
      if (added.emplace(CellKey(cell), visit.id).second) {
        const std::optional<TxCounters> guess = inferred.Counter(cell, visit.id);
        if (guess) out.Add(cell, visit.id, guess->seen, guess->not_seen);
      }
      break;  // this visit is compared here
    }
  }
  return out;
}

}  // namespace fleetmap

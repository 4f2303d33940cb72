#include "core/visibility/ray_inference.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <optional>
#include <utility>
#include <vector>

#include <absl/container/flat_hash_map.h>

#include "core/visibility/visibility_metric.h"

namespace fleetmap {
namespace {

constexpr std::uint8_t kSeenVote = 1;
constexpr std::uint8_t kNotSeenVote = 2;

}  // namespace

VisibilityMap RayInference(const VisibilityMap& map, std::span<const Transmitter> transmitters,
                           const RayInferenceOptions& options) {
  VisibilityMap inferred(map.hex_side_m());
  const double reach_m = options.reach_m;
  if (!(reach_m > 0.0)) return inferred;
  const HexGrid& grid = map.grid();
  const double step = map.hex_side_m() / 4.0;
  const FixedRatio seen_from = ToFixedRatio(1.0 - options.h_threshold);
  const FixedRatio not_seen_to = ToFixedRatio(options.h_threshold);
  // Votes per (cell key, transmitter), ordered by first vote (deterministic).
  absl::flat_hash_map<std::pair<std::uint64_t, TransmitterId>, std::size_t> vote_index;
  std::vector<std::pair<std::pair<std::uint64_t, TransmitterId>, std::uint8_t>> votes;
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
      const Eigen::Vector2d centre = grid.CellCenter(cell.cell);
      const Eigen::Vector2d offset = centre - t.position;
      const double range = offset.norm();
      if (range <= 0.0) continue;
      const Eigen::Vector2d direction = offset / range;
      // Seen: back towards the transmitter (not past it); not seen: away.
      const double sign = seen ? -1.0 : 1.0;
      const double limit = seen ? std::min(reach_m, range) : reach_m;
      for (double s = step; s <= limit; s += step) {
        const HexCell crossed = grid.PointToCell(centre + sign * s * direction);
        if (crossed == cell.cell) continue;
        if (map.Counter(crossed, t.id).has_value()) continue;  // its own counters stand
        const auto key = std::pair(CellKey(crossed), t.id);
        const auto [it, added] = vote_index.emplace(key, votes.size());
        if (added) votes.emplace_back(key, 0);
        votes[it->second].second |= seen ? kSeenVote : kNotSeenVote;
      }
    }
  }
  for (const auto& [key, vote] : votes) {
    if (vote == (kSeenVote | kNotSeenVote)) continue;  // the rays disagree: nothing inferred
    const bool seen = vote == kSeenVote;
    inferred.Add(CellFromKey(key.first), key.second, seen ? 1.0 : 0.0, seen ? 0.0 : 1.0);
  }
  return inferred;
}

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
      bool observed = false;
      for (const TxCounters& c : cell.counters) {
        observed |= c.id == theirs && c.seen + c.not_seen > 0.0;
      }
      if (!observed || map.Counter(cell.cell, mine).has_value()) continue;
      const std::optional<TxCounters> guess = inferred.Counter(cell.cell, mine);
      if (guess) out.Add(cell.cell, mine, guess->seen, guess->not_seen);
    }
  }
  return out;
}

}  // namespace fleetmap

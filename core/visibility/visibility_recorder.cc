#include "core/visibility/visibility_recorder.h"

#include <algorithm>
#include <cmath>

#include "core/common/result.h"

namespace fleetmap {

void VisibilityRecorder::Observe(const Eigen::Vector2d& position,
                                 std::span<const TransmitterId> known,
                                 std::span<const TransmitterId> seen) {
  const HexCell cell = map_.grid().PointToCell(position);
  const auto is_seen = [&](TransmitterId id) {
    return std::find(seen.begin(), seen.end(), id) != seen.end();
  };
  const bool entered = !current_ || !(*current_ == cell);
  if (count_before_first_sighting_) {
    // Entries before this instant: a transmitter new now was not seen in any
    // of them (the current hexagon's entry, if this is one, is counted below).
    for (const TransmitterId id : known) {
      if (!known_.insert(id).second) continue;
      for (const auto& [entered_cell, times] : entries_) map_.Add(entered_cell, id, 0.0, times);
      if (!entered) state_[id] = false;
    }
    if (entered) {
      const auto it = std::find_if(entries_.begin(), entries_.end(),
                                   [&](const auto& e) { return e.first == cell; });
      if (it == entries_.end()) {
        entries_.emplace_back(cell, 1);
      } else {
        ++it->second;
      }
    }
  }
  if (entered) {
    current_ = cell;
    state_.clear();
  }
  for (const TransmitterId id : known) {
    const bool now = is_seen(id);
    const auto it = state_.find(id);
    if (!entered && it != state_.end() && it->second == now) continue;  // unchanged
    state_[id] = now;
    map_.Add(cell, id, now ? 1.0 : 0.0, now ? 0.0 : 1.0);
  }
  for (const TransmitterId id : seen) {
    FLEETMAP_CHECK(std::find(known.begin(), known.end(), id) != known.end(),
                   "a seen transmitter must be known");
  }
}

VisibilityMap MergeParticleMaps(std::span<const std::pair<const VisibilityMap*, double>> maps) {
  FLEETMAP_CHECK(!maps.empty(), "no particle maps to merge");
  VisibilityMap merged(maps.front().first->hex_side_m());
  for (const auto& [map, weight] : maps) {
    FLEETMAP_CHECK(map->hex_side_m() == merged.hex_side_m(), "maps of different hex sizes");
    FLEETMAP_CHECK(std::isfinite(weight) && weight >= 0.0, "particle weights must be >= 0");
    if (weight == 0.0) continue;
    for (const VisibilityMap::Cell& cell : map->cells()) {
      for (const TxCounters& t : cell.counters) {
        merged.Add(cell.cell, t.id, weight * t.seen, weight * t.not_seen);
      }
    }
  }
  return merged;
}

}  // namespace fleetmap

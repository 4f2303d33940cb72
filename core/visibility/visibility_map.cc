#include "core/visibility/visibility_map.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "core/common/result.h"

namespace fleetmap {

VisibilityMap::VisibilityMap(double hex_side_m) : grid_(hex_side_m) {}

void VisibilityMap::Reserve(std::size_t num_cells) {
  cells_.reserve(num_cells);
  index_.reserve(num_cells);
}

std::size_t VisibilityMap::ApproximateMemoryBytes() const {
  std::size_t bytes = cells_.capacity() * sizeof(Cell);
  for (const Cell& cell : cells_) {
    if (cell.counters.capacity() > kInlineCounters) {
      bytes += cell.counters.capacity() * sizeof(TxCounters);
    }
  }
  // flat_hash_map: one slot and one control byte per bucket.
  bytes += index_.bucket_count() * (sizeof(std::pair<std::uint64_t, std::uint32_t>) + 1);
  return bytes;
}

VisibilityMap::Cell& VisibilityMap::FindOrCreate(HexCell cell) {
  const auto [it, inserted] =
      index_.try_emplace(CellKey(cell), static_cast<std::uint32_t>(cells_.size()));
  if (inserted) cells_.push_back(Cell{cell, {}});
  return cells_[it->second];
}

void VisibilityMap::Add(HexCell cell, TransmitterId id, double seen, double not_seen) {
  FLEETMAP_CHECK(std::isfinite(seen) && std::isfinite(not_seen) && seen >= 0.0 && not_seen >= 0.0,
                 "counters must be finite and >= 0, got seen=" + std::to_string(seen) +
                     " not_seen=" + std::to_string(not_seen));
  Counters& counters = FindOrCreate(cell).counters;
  const auto it = std::lower_bound(counters.begin(), counters.end(), id,
                                   [](const TxCounters& c, TransmitterId v) { return c.id < v; });
  if (it != counters.end() && it->id == id) {
    it->seen += seen;
    it->not_seen += not_seen;
  } else {
    counters.insert(it, TxCounters{id, seen, not_seen});
  }
}

const VisibilityMap::Cell* VisibilityMap::Find(HexCell cell) const {
  const std::int64_t i = IndexOf(CellKey(cell));
  return i < 0 ? nullptr : &cells_[static_cast<std::size_t>(i)];
}

std::optional<TxCounters> VisibilityMap::Counter(HexCell cell, TransmitterId id) const {
  const Cell* c = Find(cell);
  if (c == nullptr) return std::nullopt;
  for (const TxCounters& t : c->counters) {
    if (t.id == id) return t;
  }
  return std::nullopt;
}

std::map<TransmitterId, std::pair<double, double>> VisibilityMap::Totals() const {
  std::map<TransmitterId, std::pair<double, double>> totals;
  for (const Cell& cell : cells_) {
    for (const TxCounters& t : cell.counters) {
      auto& [seen, not_seen] = totals[t.id];
      seen += t.seen;
      not_seen += t.not_seen;
    }
  }
  return totals;
}

void VisibilityMap::AddMap(const VisibilityMap& other) {
  FLEETMAP_CHECK(other.hex_side_m() == hex_side_m(), "maps of different hex sizes");
  Reserve(cells_.size() + other.cells_.size());
  for (const Cell& cell : other.cells_) {
    for (const TxCounters& t : cell.counters) Add(cell.cell, t.id, t.seen, t.not_seen);
  }
}

VisibilityMap VisibilityMap::RenameTransmitters(
    const absl::flat_hash_map<TransmitterId, TransmitterId>& new_from_old) const {
  VisibilityMap renamed(hex_side_m());
  renamed.Reserve(cells_.size());
  for (const Cell& cell : cells_) {
    for (const TxCounters& t : cell.counters) {
      const auto it = new_from_old.find(t.id);
      if (it == new_from_old.end()) continue;
      FLEETMAP_CHECK(!renamed.Counter(cell.cell, it->second).has_value(),
                     "transmitter renaming is not injective");
      renamed.Add(cell.cell, it->second, t.seen, t.not_seen);
    }
  }
  return renamed;
}

bool operator==(const VisibilityMap& a, const VisibilityMap& b) {
  if (a.hex_side_m() != b.hex_side_m() || a.num_cells() != b.num_cells()) return false;
  for (const VisibilityMap::Cell& cell : a.cells_) {
    const VisibilityMap::Cell* other = b.Find(cell.cell);
    if (other == nullptr || !(other->counters == cell.counters)) return false;
  }
  return true;
}

VisibilityMap TransformVisibilityMap(const VisibilityMap& source,
                                     const Rigid2d& target_from_source) {
  const HexGrid& grid = source.grid();
  VisibilityMap target(source.hex_side_m());
  target.Reserve(source.num_cells());
  for (const VisibilityMap::Cell& cell : source.cells()) {
    const HexCell moved = grid.PointToCell(target_from_source * grid.CellCenter(cell.cell));
    for (const TxCounters& t : cell.counters) target.Add(moved, t.id, t.seen, t.not_seen);
  }
  return target;
}

}  // namespace fleetmap

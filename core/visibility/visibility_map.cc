#include "core/visibility/visibility_map.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "core/common/result.h"
#include "core/hexgrid/cell_mover.h"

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

void VisibilityMap::AddCounters(HexCell cell, std::span<const TxCounters> sorted) {
  for (const TxCounters& t : sorted) {
    FLEETMAP_CHECK(
        std::isfinite(t.seen) && std::isfinite(t.not_seen) && t.seen >= 0.0 && t.not_seen >= 0.0,
        "counters must be finite and >= 0, got seen=" + std::to_string(t.seen) +
            " not_seen=" + std::to_string(t.not_seen));
  }
  const std::size_t before = cells_.size();
  Counters& counters = FindOrCreate(cell).counters;
  if (cells_.size() != before) {
    counters.assign(sorted.begin(), sorted.end());  // a new cell
    return;
  }
  // Both sorted by id. Usually the cell already holds every id: add in place.
  std::size_t found = 0;
  for (auto a = counters.begin(); a != counters.end() && found < sorted.size(); ++a) {
    if (a->id == sorted[found].id) ++found;
  }
  if (found == sorted.size()) {
    auto a = counters.begin();
    for (const TxCounters& t : sorted) {
      while (a->id != t.id) ++a;
      a->seen += t.seen;  // eqs. 3.15, 3.16
      a->not_seen += t.not_seen;
    }
    return;
  }
  // Otherwise one merge pass.
  Counters merged;
  auto a = counters.begin();
  auto b = sorted.begin();
  while (a != counters.end() || b != sorted.end()) {
    if (b == sorted.end() || (a != counters.end() && a->id < b->id)) {
      merged.push_back(*a++);
    } else if (a == counters.end() || b->id < a->id) {
      merged.push_back(*b++);
    } else {
      merged.push_back({a->id, a->seen + b->seen, a->not_seen + b->not_seen});
      ++a;
      ++b;
    }
  }
  counters = std::move(merged);
}

void VisibilityMap::AddMap(const VisibilityMap& other) {
  FLEETMAP_CHECK(other.hex_side_m() == hex_side_m(), "maps of different hex sizes");
  // Reserving on every call would rehash the index each time a map is added
  // to a growing sum; reserve only into an empty map.
  if (cells_.empty()) Reserve(other.cells_.size());
  for (const Cell& cell : other.cells_) AddCounters(cell.cell, cell.counters);
}

void VisibilityMap::SubtractMap(const VisibilityMap& other) {
  FLEETMAP_CHECK(other.hex_side_m() == hex_side_m(), "maps of different hex sizes");
  for (const Cell& cell : other.cells_) {
    const auto found = index_.find(CellKey(cell.cell));
    FLEETMAP_CHECK(found != index_.end(), "SubtractMap: a cell that was never added");
    Counters& counters = cells_[found->second].counters;
    auto a = counters.begin();
    for (const TxCounters& t : cell.counters) {
      while (a != counters.end() && a->id < t.id) ++a;
      FLEETMAP_CHECK(a != counters.end() && a->id == t.id,
                     "SubtractMap: a counter that was never added");
      // Rounding may leave -0.5 ulp where the exact difference is 0.
      a->seen = std::max(0.0, a->seen - t.seen);
      a->not_seen = std::max(0.0, a->not_seen - t.not_seen);
    }
    counters.erase(
        std::remove_if(counters.begin(), counters.end(),
                       [](const TxCounters& c) { return c.seen <= 0.0 && c.not_seen <= 0.0; }),
        counters.end());
    if (!counters.empty()) continue;
    // Remove the cell: the last cell takes its slot.
    const std::uint32_t slot = found->second;
    index_.erase(found);
    if (slot + 1 != cells_.size()) {
      cells_[slot] = std::move(cells_.back());
      index_[CellKey(cells_[slot].cell)] = slot;
    }
    cells_.pop_back();
  }
}

namespace {

// A new map holding every cell of source at move(cell), its counters renamed
// through new_from_old (ids not in it dropped; null: kept as they are);
// cells landing in one hexagon are accumulated. One pass, one map built.
template <typename Move>
VisibilityMap MovedCopy(const VisibilityMap& source, Move move,
                        const absl::flat_hash_map<TransmitterId, TransmitterId>* new_from_old) {
  VisibilityMap target(source.hex_side_m());
  target.Reserve(source.num_cells());
  VisibilityMap::Counters counters;
  for (const VisibilityMap::Cell& cell : source.cells()) {
    if (new_from_old == nullptr) {
      target.AddCounters(move(cell.cell), cell.counters);
      continue;
    }
    counters.clear();
    for (const TxCounters& t : cell.counters) {
      const auto it = new_from_old->find(t.id);
      if (it != new_from_old->end()) counters.push_back({it->second, t.seen, t.not_seen});
    }
    if (counters.empty()) continue;
    std::sort(counters.begin(), counters.end(),
              [](const TxCounters& x, const TxCounters& y) { return x.id < y.id; });
    for (std::size_t k = 1; k < counters.size(); ++k) {
      FLEETMAP_CHECK(counters[k - 1].id != counters[k].id, "transmitter renaming is not injective");
    }
    target.AddCounters(move(cell.cell), counters);
  }
  return target;
}

}  // namespace

VisibilityMap VisibilityMap::RenameTransmitters(
    const absl::flat_hash_map<TransmitterId, TransmitterId>& new_from_old) const {
  return MovedCopy(
      *this, [](HexCell cell) { return cell; }, &new_from_old);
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
  const CellMover mover(grid, target_from_source);
  return MovedCopy(
      source, [&](HexCell cell) { return mover.Land(grid.CellCenter(cell)); }, nullptr);
}

VisibilityMap TransformAndRename(
    const VisibilityMap& source, const Rigid2d& target_from_source,
    const absl::flat_hash_map<TransmitterId, TransmitterId>& new_from_old) {
  const HexGrid& grid = source.grid();
  const CellMover mover(grid, target_from_source);
  return MovedCopy(
      source, [&](HexCell cell) { return mover.Land(grid.CellCenter(cell)); }, &new_from_old);
}

}  // namespace fleetmap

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

void VisibilityMap::SubtractCounters(HexCell cell, std::span<const TxCounters> sorted) {
  const auto found = index_.find(CellKey(cell));
  FLEETMAP_CHECK(found != index_.end(), "SubtractMap: a cell that was never added");
  Counters& counters = cells_[found->second].counters;
  auto a = counters.begin();
  for (const TxCounters& t : sorted) {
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
  if (!counters.empty()) return;
  // Remove the cell: the last cell takes its slot.
  const std::uint32_t slot = found->second;
  index_.erase(found);
  if (slot + 1 != cells_.size()) {
    cells_[slot] = std::move(cells_.back());
    index_[CellKey(cells_[slot].cell)] = slot;
  }
  cells_.pop_back();
}

void VisibilityMap::SubtractMap(const VisibilityMap& other) {
  FLEETMAP_CHECK(other.hex_side_m() == hex_side_m(), "maps of different hex sizes");
  for (const Cell& cell : other.cells_) SubtractCounters(cell.cell, cell.counters);
}

void VisibilityMap::AddFlat(const FlatVisibility& other) {
  FLEETMAP_CHECK(other.hex_side_m == hex_side_m(), "maps of different hex sizes");
  if (cells_.empty()) Reserve(other.num_cells());
  for (std::size_t i = 0; i < other.num_cells(); ++i) {
    AddCounters(other.cells[i], other.CountersOf(i));
  }
}

void VisibilityMap::SubtractFlat(const FlatVisibility& other) {
  FLEETMAP_CHECK(other.hex_side_m == hex_side_m(), "maps of different hex sizes");
  for (std::size_t i = 0; i < other.num_cells(); ++i) {
    SubtractCounters(other.cells[i], other.CountersOf(i));
  }
}

VisibilityMap VisibilityMap::FromFlat(const FlatVisibility& flat) {
  VisibilityMap map(flat.hex_side_m);
  map.AddFlat(flat);
  return map;
}

namespace {

using Renaming = absl::flat_hash_map<TransmitterId, TransmitterId>;

// The counters of a cell renamed through new_from_old (ids not in it
// dropped; null: kept), sorted by id.
void Renamed(const VisibilityMap::Counters& counters, const Renaming* new_from_old,
             std::vector<TxCounters>& out) {
  out.clear();
  for (const TxCounters& t : counters) {
    if (new_from_old == nullptr) {
      out.push_back(t);
      continue;
    }
    const auto it = new_from_old->find(t.id);
    if (it != new_from_old->end()) out.push_back({it->second, t.seen, t.not_seen});
  }
  if (new_from_old == nullptr) return;
  std::sort(out.begin(), out.end(),
            [](const TxCounters& x, const TxCounters& y) { return x.id < y.id; });
  for (std::size_t k = 1; k < out.size(); ++k) {
    FLEETMAP_CHECK(out[k - 1].id != out[k].id, "transmitter renaming is not injective");
  }
}

// Every cell of source at move(cell), its counters renamed; cells landing in
// one hexagon are accumulated in source order (3.3.2), and target cells come
// in the order of the first source cell with counters landing there. One
// hash look-up per source cell and no allocation per cell.
template <typename Move>
FlatVisibility MovedFlat(const VisibilityMap& source, Move move, const Renaming* new_from_old) {
  const std::size_t n = source.num_cells();
  FlatVisibility flat;
  flat.hex_side_m = source.hex_side_m();
  // The sources of every target cell, as a linked list in source order.
  absl::flat_hash_map<std::uint64_t, std::uint32_t> index;
  index.reserve(n);
  flat.cells.reserve(n);
  std::vector<std::int32_t> first, last, next(n, -1);
  std::size_t total = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const VisibilityMap::Cell& cell = source.cells()[i];
    if (new_from_old != nullptr &&
        std::none_of(cell.counters.begin(), cell.counters.end(),
                     [&](const TxCounters& t) { return new_from_old->contains(t.id); })) {
      continue;  // nothing left after renaming: creates no cell
    }
    total += cell.counters.size();
    const HexCell target = move(cell.cell);
    const auto [it, inserted] =
        index.try_emplace(CellKey(target), static_cast<std::uint32_t>(flat.cells.size()));
    const auto source_index = static_cast<std::int32_t>(i);
    if (inserted) {
      flat.cells.push_back(target);
      first.push_back(source_index);
      last.push_back(source_index);
    } else {
      next[last[it->second]] = source_index;
      last[it->second] = source_index;
    }
  }
  // Their counters, summed (eqs. 3.15, 3.16 within one map).
  flat.begin.reserve(flat.cells.size() + 1);
  flat.counters.reserve(total);
  std::vector<TxCounters> renamed, merged;
  for (std::size_t j = 0; j < flat.cells.size(); ++j) {
    const std::size_t start = flat.counters.size();
    for (std::int32_t i = first[j]; i >= 0; i = next[i]) {
      Renamed(source.cells()[i].counters, new_from_old, renamed);
      if (flat.counters.size() == start) {
        flat.counters.insert(flat.counters.end(), renamed.begin(), renamed.end());
        continue;
      }
      // Merge two sorted lists, adding where ids meet.
      merged.clear();
      auto a = flat.counters.begin() + static_cast<std::ptrdiff_t>(start);
      auto b = renamed.begin();
      while (a != flat.counters.end() || b != renamed.end()) {
        if (b == renamed.end() || (a != flat.counters.end() && a->id < b->id)) {
          merged.push_back(*a++);
        } else if (a == flat.counters.end() || b->id < a->id) {
          merged.push_back(*b++);
        } else {
          merged.push_back({a->id, a->seen + b->seen, a->not_seen + b->not_seen});
          ++a;
          ++b;
        }
      }
      flat.counters.resize(start);
      flat.counters.insert(flat.counters.end(), merged.begin(), merged.end());
    }
    flat.begin.push_back(static_cast<std::uint32_t>(flat.counters.size()));
  }
  return flat;
}

}  // namespace

VisibilityMap VisibilityMap::RenameTransmitters(const Renaming& new_from_old) const {
  return FromFlat(RenameTransmittersFlat(*this, new_from_old));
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
  return VisibilityMap::FromFlat(MovedFlat(
      source, [&](HexCell cell) { return mover.Land(grid.CellCenter(cell)); }, nullptr));
}

VisibilityMap TransformAndRename(const VisibilityMap& source, const Rigid2d& target_from_source,
                                 const Renaming& new_from_old) {
  return VisibilityMap::FromFlat(TransformAndRenameFlat(source, target_from_source, new_from_old));
}

FlatVisibility TransformAndRenameFlat(const VisibilityMap& source,
                                      const Rigid2d& target_from_source,
                                      const Renaming& new_from_old) {
  const HexGrid& grid = source.grid();
  const CellMover mover(grid, target_from_source);
  return MovedFlat(
      source, [&](HexCell cell) { return mover.Land(grid.CellCenter(cell)); }, &new_from_old);
}

FlatVisibility RenameTransmittersFlat(const VisibilityMap& source, const Renaming& new_from_old) {
  return MovedFlat(
      source, [](HexCell cell) { return cell; }, &new_from_old);
}

}  // namespace fleetmap

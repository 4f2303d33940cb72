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
  // Built in place: pushing a Cell{cell, {}} copied all 400 bytes.
  if (inserted) cells_.emplace_back(cell);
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
  AddValidCounters(cell, sorted);
}

void VisibilityMap::AddValidCounters(HexCell cell, std::span<const TxCounters> sorted) {
  const std::size_t before = cells_.size();
  Counters& counters = FindOrCreate(cell).counters;
  if (cells_.size() != before) {
    counters.assign(sorted.begin(), sorted.end());  // a new cell
    return;
  }
  AddValidCountersTo(counters, sorted);
}

void VisibilityMap::AddValidCountersTo(Counters& counters, std::span<const TxCounters> sorted) {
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

void VisibilityMap::Prefetch(HexCell cell) const {
  const auto it = index_.find(CellKey(cell));
  if (it == index_.end()) return;
  const char* p = reinterpret_cast<const char*>(&cells_[it->second]);
  for (std::size_t offset = 0; offset < sizeof(Cell); offset += 64) {
    __builtin_prefetch(p + offset, /*rw=*/1);
  }
}

void VisibilityMap::AddMap(const VisibilityMap& other) {
  FLEETMAP_CHECK(other.hex_side_m() == hex_side_m(), "maps of different hex sizes");
  // Reserving on every call would rehash the index each time a map is added
  // to a growing sum; reserve only into an empty map.
  if (cells_.empty()) Reserve(other.cells_.size());
  const std::size_t n = other.cells_.size();
  for (std::size_t i = 0; i < n; ++i) {
    if (i + kPrefetchAhead < n) Prefetch(other.cells_[i + kPrefetchAhead].cell);
    AddValidCounters(other.cells_[i].cell, other.cells_[i].counters);
  }
}

void VisibilityMap::SubtractMap(const VisibilityMap& other) {
  FLEETMAP_CHECK(other.hex_side_m() == hex_side_m(), "maps of different hex sizes");
  const std::size_t n = other.cells_.size();
  for (std::size_t i = 0; i < n; ++i) {
    if (i + kPrefetchAhead < n) Prefetch(other.cells_[i + kPrefetchAhead].cell);
    SubtractCellAt(other.cells_[i].cell, other.cells_[i].counters);
  }
}

void VisibilityMap::SubtractCellAt(HexCell cell, std::span<const TxCounters> sorted) {
  const auto found = index_.find(CellKey(cell));
  FLEETMAP_CHECK(found != index_.end(), "SubtractMap: a cell that was never added");
  SubtractCell(found, sorted, /*remove_empty=*/true);
}

void VisibilityMap::SubtractCell(IndexIterator found, std::span<const TxCounters> sorted,
                                 bool remove_empty) {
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
  if (!counters.empty() || !remove_empty) return;
  // Remove the cell: the last cell takes its slot.
  const std::uint32_t slot = found->second;
  index_.erase(found);
  if (slot + 1 != cells_.size()) {
    cells_[slot] = std::move(cells_.back());
    index_[CellKey(cells_[slot].cell)] = slot;
  }
  cells_.pop_back();
}

void VisibilityMap::ReplaceMap(const VisibilityMap& old_part, const VisibilityMap& new_part) {
  FLEETMAP_CHECK(old_part.hex_side_m() == hex_side_m() && new_part.hex_side_m() == hex_side_m(),
                 "maps of different hex sizes");
  FLEETMAP_CHECK(&old_part != &new_part && &old_part != this && &new_part != this,
                 "ReplaceMap: the parts must be distinct maps other than this one");
  // Every cell's counters get their subtraction before their addition, as
  // in SubtractMap then AddMap: a cell of new_part is added alone only where
  // old_part lacks it or has it before the current place (already
  // subtracted); where old_part has it further on, the old cells up to it
  // are subtracted first.
  const std::size_t n_old = old_part.cells_.size();
  const std::size_t n_new = new_part.cells_.size();
  std::size_t i = 0;
  for (std::size_t j = 0; j < n_new;) {
    if (j + kPrefetchAhead < n_new) Prefetch(new_part.cells_[j + kPrefetchAhead].cell);
    const Cell& added = new_part.cells_[j];
    if (i < n_old && old_part.cells_[i].cell == added.cell) {
      const auto found = index_.find(CellKey(added.cell));
      FLEETMAP_CHECK(found != index_.end(), "ReplaceMap: a cell that was never added");
      // Not removed when emptied: the addition refills it (a cell of a map
      // holds counters).
      SubtractCell(found, old_part.cells_[i].counters, /*remove_empty=*/false);
      AddValidCountersTo(cells_[found->second].counters, added.counters);
      ++i;
      ++j;
      continue;
    }
    const std::int64_t k = old_part.IndexOf(CellKey(added.cell));
    if (k > static_cast<std::int64_t>(i)) {
      for (; i < static_cast<std::size_t>(k); ++i) {
        SubtractCellAt(old_part.cells_[i].cell, old_part.cells_[i].counters);
      }
      continue;  // now aligned
    }
    AddValidCounters(added.cell, added.counters);
    ++j;
  }
  for (; i < n_old; ++i) SubtractCellAt(old_part.cells_[i].cell, old_part.cells_[i].counters);
}

template <typename Move>
void VisibilityMap::MoveCells(const VisibilityMap& source, Move move,
                              const absl::flat_hash_map<TransmitterId, TransmitterId>* new_from_old,
                              VisibilityMap* target) {
  FLEETMAP_CHECK(target != &source, "MoveCells: target is the source");
  if (target->hex_side_m() != source.hex_side_m()) {
    *target = VisibilityMap(source.hex_side_m());
  }
  target->cells_.clear();  // capacity kept
  target->index_.clear();
  target->Reserve(source.num_cells());
  if (new_from_old == nullptr) {
    for (const Cell& cell : source.cells_) target->AddValidCounters(move(cell.cell), cell.counters);
    return;
  }
  // Neighbouring cells mostly hold the same transmitters: the renaming of a
  // cell's id list (which source counters survive, in which order) is kept
  // and reused while the next cell's ids are the same, instead of one hash
  // look-up per counter and a sort per cell.
  absl::InlinedVector<TransmitterId, kInlineCounters> pattern_ids;
  struct Pick {
    TransmitterId id;    // renamed
    std::uint32_t from;  // index into the source cell's counters
  };
  absl::InlinedVector<Pick, kInlineCounters> picks;
  bool have_pattern = false;
  Counters counters;
  for (const Cell& cell : source.cells_) {
    const bool same = have_pattern && cell.counters.size() == pattern_ids.size() &&
                      std::equal(cell.counters.begin(), cell.counters.end(), pattern_ids.begin(),
                                 [](const TxCounters& c, TransmitterId id) { return c.id == id; });
    if (!same) {
      pattern_ids.clear();
      picks.clear();
      for (std::uint32_t k = 0; k < cell.counters.size(); ++k) {
        pattern_ids.push_back(cell.counters[k].id);
        const auto it = new_from_old->find(cell.counters[k].id);
        if (it != new_from_old->end()) picks.push_back({it->second, k});
      }
      std::sort(picks.begin(), picks.end(),
                [](const Pick& x, const Pick& y) { return x.id < y.id; });
      for (std::size_t k = 1; k < picks.size(); ++k) {
        FLEETMAP_CHECK(picks[k - 1].id != picks[k].id, "transmitter renaming is not injective");
      }
      have_pattern = true;
    }
    if (picks.empty()) continue;
    counters.resize(picks.size());  // filled in place (see AddCellRecords)
    for (std::size_t i = 0; i < picks.size(); ++i) {
      const TxCounters& t = cell.counters[picks[i].from];
      counters[i].id = picks[i].id;
      counters[i].seen = t.seen;
      counters[i].not_seen = t.not_seen;
    }
    target->AddValidCounters(move(cell.cell), counters);
  }
}

VisibilityMap VisibilityMap::RenameTransmitters(
    const absl::flat_hash_map<TransmitterId, TransmitterId>& new_from_old) const {
  VisibilityMap target(hex_side_m());
  RenameTransmittersInto(*this, new_from_old, &target);
  return target;
}

void RenameTransmittersInto(const VisibilityMap& source,
                            const absl::flat_hash_map<TransmitterId, TransmitterId>& new_from_old,
                            VisibilityMap* target) {
  VisibilityMap::MoveCells(
      source, [](HexCell cell) { return cell; }, &new_from_old, target);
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
  VisibilityMap target(source.hex_side_m());
  VisibilityMap::MoveCells(
      source, [&](HexCell cell) { return mover.Land(grid.CellCenter(cell)); }, nullptr, &target);
  return target;
}

VisibilityMap TransformAndRename(
    const VisibilityMap& source, const Rigid2d& target_from_source,
    const absl::flat_hash_map<TransmitterId, TransmitterId>& new_from_old) {
  VisibilityMap target(source.hex_side_m());
  TransformAndRenameInto(source, target_from_source, new_from_old, &target);
  return target;
}

void TransformAndRenameInto(const VisibilityMap& source, const Rigid2d& target_from_source,
                            const absl::flat_hash_map<TransmitterId, TransmitterId>& new_from_old,
                            VisibilityMap* target) {
  const HexGrid& grid = source.grid();
  const CellMover mover(grid, target_from_source);
  VisibilityMap::MoveCells(
      source, [&](HexCell cell) { return mover.Land(grid.CellCenter(cell)); }, &new_from_old,
      target);
}

}  // namespace fleetmap

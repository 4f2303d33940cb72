#include "core/visibility/visibility_map.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "core/common/result.h"
#include "core/hexgrid/cell_mover.h"
#include "core/hexgrid/hex_overlap.h"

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
  Counters& counters = cells_[found->second].counters;
  SubtractCounters(counters, sorted, /*required=*/true);
  if (counters.empty()) RemoveCell(found);
}

void VisibilityMap::SubtractCounters(Counters& counters, std::span<const TxCounters> sorted,
                                     bool required) {
  auto a = counters.begin();
  for (const TxCounters& t : sorted) {
    while (a != counters.end() && a->id < t.id) ++a;
    if (a == counters.end() || a->id != t.id) {
      FLEETMAP_CHECK(!required, "SubtractMap: a counter that was never added");
      continue;
    }
    // Rounding may leave -0.5 ulp where the exact difference is 0.
    a->seen = std::max(0.0, a->seen - t.seen);
    a->not_seen = std::max(0.0, a->not_seen - t.not_seen);
  }
  counters.erase(
      std::remove_if(counters.begin(), counters.end(),
                     [](const TxCounters& c) { return c.seen <= 0.0 && c.not_seen <= 0.0; }),
      counters.end());
}

void VisibilityMap::RemoveCell(IndexIterator found) {
  const std::uint32_t slot = found->second;
  index_.erase(found);
  if (slot + 1 != cells_.size()) {
    cells_[slot] = std::move(cells_.back());
    index_[CellKey(cells_[slot].cell)] = slot;
  }
  cells_.pop_back();
}

namespace {

// A cell's counters renamed through new_from_old (ids not in it dropped) and
// sorted by id; null new_from_old: the counters as they are. Neighbouring
// cells mostly hold the same transmitters: the renaming of a cell's id list
// (which counters survive, in which order) is kept and reused while the next
// cell's ids are the same, instead of one hash look-up per counter and a
// sort per cell.
class Renamer {
 public:
  explicit Renamer(const absl::flat_hash_map<TransmitterId, TransmitterId>* new_from_old)
      : new_from_old_(new_from_old) {}

  // Valid until the next call.
  std::span<const TxCounters> operator()(const VisibilityMap::Cell& cell) {
    if (new_from_old_ == nullptr) return cell.counters;
    const bool same = have_pattern_ && cell.counters.size() == pattern_ids_.size() &&
                      std::equal(cell.counters.begin(), cell.counters.end(), pattern_ids_.begin(),
                                 [](const TxCounters& t, TransmitterId id) { return t.id == id; });
    if (!same) {
      pattern_ids_.clear();
      picks_.clear();
      for (std::uint32_t k = 0; k < cell.counters.size(); ++k) {
        pattern_ids_.push_back(cell.counters[k].id);
        const auto it = new_from_old_->find(cell.counters[k].id);
        if (it != new_from_old_->end()) picks_.push_back({it->second, k});
      }
      std::sort(picks_.begin(), picks_.end(),
                [](const Pick& x, const Pick& y) { return x.id < y.id; });
      for (std::size_t k = 1; k < picks_.size(); ++k) {
        FLEETMAP_CHECK(picks_[k - 1].id != picks_[k].id, "transmitter renaming is not injective");
      }
      have_pattern_ = true;
    }
    counters_.resize(picks_.size());  // filled in place (see AddCellRecords)
    for (std::size_t i = 0; i < picks_.size(); ++i) {
      const TxCounters& t = cell.counters[picks_[i].from];
      counters_[i].id = picks_[i].id;
      counters_[i].seen = t.seen;
      counters_[i].not_seen = t.not_seen;
    }
    return counters_;
  }

 private:
  struct Pick {
    TransmitterId id;    // renamed
    std::uint32_t from;  // index into the source cell's counters
  };
  const absl::flat_hash_map<TransmitterId, TransmitterId>* new_from_old_;
  absl::InlinedVector<TransmitterId, VisibilityMap::kInlineCounters> pattern_ids_;
  absl::InlinedVector<Pick, VisibilityMap::kInlineCounters> picks_;
  bool have_pattern_ = false;
  VisibilityMap::Counters counters_;
};

// Calls f(index of the source cell, its renamed counters) for every cell of
// source with a counter left after renaming.
template <typename F>
void ForEachRenamedCell(const VisibilityMap& source,
                        const absl::flat_hash_map<TransmitterId, TransmitterId>* new_from_old,
                        F f) {
  Renamer rename(new_from_old);
  for (std::size_t i = 0; i < source.num_cells(); ++i) {
    const std::span<const TxCounters> counters = rename(source.cells()[i]);
    if (!counters.empty()) f(i, counters);
  }
}

// The order ReplaceMoved walks two source maps in: (q, r), the order of
// canonical maps (map files, DDS samples).
bool Before(HexCell a, HexCell b) { return a.q < b.q || (a.q == b.q && a.r < b.r); }

}  // namespace

std::vector<HexCell> VisibilityMap::Landings(const Moved& part) const {
  FLEETMAP_CHECK(part.source != nullptr && part.source->hex_side_m() == hex_side_m(),
                 "maps of different hex sizes");
  const VisibilityMap& source = *part.source;
  std::vector<HexCell> landed(source.cells_.size());
  if (part.target_from_source == nullptr) {
    for (std::size_t i = 0; i < landed.size(); ++i) landed[i] = source.cells_[i].cell;
    return landed;
  }
  const CellMover mover(grid_, *part.target_from_source);
  for (std::size_t i = 0; i < landed.size(); ++i) {
    landed[i] = mover.Land(grid_.CellCenter(source.cells_[i].cell));
  }
  return landed;
}

std::span<const HexCell> VisibilityMap::LandingsOf(const Moved& part,
                                                   std::vector<HexCell>& scratch) const {
  FLEETMAP_CHECK(part.source != nullptr && part.source != this, "a moved part of a map is itself");
  if (part.landed != nullptr) {
    FLEETMAP_CHECK(part.landed->size() == part.source->num_cells(),
                   "the landings are not the source map's");
    return *part.landed;
  }
  scratch = Landings(part);
  return scratch;
}

void VisibilityMap::AddMoved(const Moved& part) {
  std::vector<HexCell> scratch;
  const std::span<const HexCell> landed = LandingsOf(part, scratch);
  if (cells_.empty()) Reserve(landed.size());
  ForEachRenamedCell(*part.source, part.new_from_old,
                     [&](std::size_t i, std::span<const TxCounters> counters) {
                       if (i + kPrefetchAhead < landed.size()) Prefetch(landed[i + kPrefetchAhead]);
                       AddValidCounters(landed[i], counters);
                     });
}

void VisibilityMap::SubtractMovedKeepingCells(const Moved& part,
                                              std::vector<std::uint64_t>* emptied) {
  std::vector<HexCell> scratch;
  const std::span<const HexCell> landed = LandingsOf(part, scratch);
  ForEachRenamedCell(*part.source, part.new_from_old,
                     [&](std::size_t i, std::span<const TxCounters> counters) {
                       if (i + kPrefetchAhead < landed.size()) Prefetch(landed[i + kPrefetchAhead]);
                       SubtractLanded(landed[i], counters, emptied);
                     });
}

void VisibilityMap::RemoveIfEmpty(std::span<const std::uint64_t> keys) {
  for (const std::uint64_t key : keys) {
    const auto found = index_.find(key);
    if (found != index_.end() && cells_[found->second].counters.empty()) RemoveCell(found);
  }
}

void VisibilityMap::SubtractMoved(const Moved& part) {
  std::vector<std::uint64_t> emptied;
  SubtractMovedKeepingCells(part, &emptied);
  RemoveIfEmpty(emptied);
}

void VisibilityMap::SubtractLanded(HexCell landed, std::span<const TxCounters> counters,
                                   std::vector<std::uint64_t>* emptied) {
  const std::uint64_t key = CellKey(landed);
  const auto found = index_.find(key);
  if (found == index_.end()) return;  // rounding took it to zero before
  Counters& cell = cells_[found->second].counters;
  if (cell.empty()) return;
  SubtractCounters(cell, counters, /*required=*/false);
  if (cell.empty()) emptied->push_back(key);
}

void VisibilityMap::ReplaceMoved(const Moved& old_part, const Moved& new_part) {
  // The two sources are walked together in (q, r) order: a cell both hold
  // (an agent's revisions share most cells) that lands in the same hexagon
  // under both moves is one look-up here, its old counters subtracted and
  // its new ones added; the others are subtracted or added alone. Sources
  // in another order give the same sum, with fewer cells paired.
  std::vector<HexCell> old_scratch, new_scratch;
  const std::span<const HexCell> old_landed = LandingsOf(old_part, old_scratch);
  const std::span<const HexCell> new_landed = LandingsOf(new_part, new_scratch);
  const VisibilityMap::CellStore& old_cells = old_part.source->cells_;
  const VisibilityMap::CellStore& new_cells = new_part.source->cells_;
  const std::size_t n_old = old_cells.size(), n_new = new_cells.size();
  Renamer old_names(old_part.new_from_old), new_names(new_part.new_from_old);
  std::vector<std::uint64_t> emptied;
  const auto add = [this](HexCell landed, std::span<const TxCounters> counters) {
    if (!counters.empty()) AddValidCounters(landed, counters);
  };
  std::size_t i = 0, j = 0;
  while (i < n_old || j < n_new) {
    if (j + kPrefetchAhead < n_new) Prefetch(new_landed[j + kPrefetchAhead]);
    if (j == n_new || (i < n_old && Before(old_cells[i].cell, new_cells[j].cell))) {
      SubtractLanded(old_landed[i], old_names(old_cells[i]), &emptied);
      ++i;
      continue;
    }
    if (i == n_old || Before(new_cells[j].cell, old_cells[i].cell)) {
      add(new_landed[j], new_names(new_cells[j]));
      ++j;
      continue;
    }
    const std::span<const TxCounters> old_counters = old_names(old_cells[i]);
    const std::span<const TxCounters> new_counters = new_names(new_cells[j]);
    const auto found =
        old_landed[i] == new_landed[j] ? index_.find(CellKey(new_landed[j])) : index_.end();
    if (found != index_.end()) {
      Counters& cell = cells_[found->second].counters;
      if (!cell.empty()) SubtractCounters(cell, old_counters, /*required=*/false);
      if (!new_counters.empty()) AddValidCountersTo(cell, new_counters);
      if (cell.empty()) emptied.push_back(found->first);
    } else {
      SubtractLanded(old_landed[i], old_counters, &emptied);
      add(new_landed[j], new_counters);
    }
    ++i;
    ++j;
  }
  RemoveIfEmpty(emptied);
}

template <typename Move>
VisibilityMap VisibilityMap::MoveCells(
    const VisibilityMap& source, Move move,
    const absl::flat_hash_map<TransmitterId, TransmitterId>* new_from_old) {
  VisibilityMap target(source.hex_side_m());
  target.Reserve(source.num_cells());
  ForEachRenamedCell(source, new_from_old,
                     [&](std::size_t i, std::span<const TxCounters> counters) {
                       target.AddValidCounters(move(source.cells_[i].cell), counters);
                     });
  return target;
}

VisibilityMap VisibilityMap::RenameTransmitters(
    const absl::flat_hash_map<TransmitterId, TransmitterId>& new_from_old) const {
  return MoveCells(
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
  return VisibilityMap::MoveCells(
      source, [&](HexCell cell) { return mover.Land(grid.CellCenter(cell)); }, nullptr);
}

VisibilityMap TransformAndRename(
    const VisibilityMap& source, const Rigid2d& target_from_source,
    const absl::flat_hash_map<TransmitterId, TransmitterId>& new_from_old) {
  const HexGrid& grid = source.grid();
  const CellMover mover(grid, target_from_source);
  return VisibilityMap::MoveCells(
      source, [&](HexCell cell) { return mover.Land(grid.CellCenter(cell)); }, &new_from_old);
}

VisibilityMap AreaWeightedMove(const VisibilityMap& source, const Rigid2d& target_from_source,
                               double min_coverage) {
  const AreaSharer sharer(source.grid(), target_from_source);
  // Per target hexagon and transmitter: the weighted counters (sums) and the
  // covered share of the target (coverage's W_Y).
  VisibilityMap sums(source.hex_side_m());
  VisibilityMap coverage(source.hex_side_m());
  sums.Reserve(2 * source.num_cells());
  coverage.Reserve(2 * source.num_cells());
  std::vector<TxCounters> scaled, covered;
  for (const VisibilityMap::Cell& cell : source.cells()) {
    for (const AreaShare& share : sharer.Shares(cell.cell)) {
      scaled.clear();
      covered.clear();
      for (const TxCounters& c : cell.counters) {
        scaled.push_back({c.id, share.fraction * c.seen, share.fraction * c.not_seen});
        covered.push_back({c.id, share.fraction, 0.0});
      }
      sums.AddCounters(share.cell, scaled);
      coverage.AddCounters(share.cell, covered);
    }
  }
  VisibilityMap out(source.hex_side_m());
  out.Reserve(sums.num_cells());
  std::vector<TxCounters> mean;
  for (const VisibilityMap::Cell& cell : sums.cells()) {
    // Both maps got the same ids in the same cells, sorted alike.
    const VisibilityMap::Cell* cover = coverage.Find(cell.cell);
    FLEETMAP_CHECK(cover != nullptr && cover->counters.size() == cell.counters.size(),
                   "coverage must follow the sums");
    mean.clear();
    for (std::size_t k = 0; k < cell.counters.size(); ++k) {
      const double share = cover->counters[k].seen;
      if (share < min_coverage) continue;
      mean.push_back(
          {cell.counters[k].id, cell.counters[k].seen / share, cell.counters[k].not_seen / share});
    }
    if (!mean.empty()) out.AddCounters(cell.cell, mean);
  }
  return out;
}

}  // namespace fleetmap

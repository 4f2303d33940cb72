#ifndef FLEETMAP_CORE_VISIBILITY_VISIBILITY_MAP_H_
#define FLEETMAP_CORE_VISIBILITY_VISIBILITY_MAP_H_

#include <cstdint>
#include <map>
#include <optional>
#include <span>
#include <vector>

#include <absl/container/flat_hash_map.h>
#include <absl/container/inlined_vector.h>

#include "core/common/association.h"
#include "core/common/huge_page_allocator.h"
#include "core/hexgrid/hex_grid.h"
#include "core/transform/rigid2d.h"

namespace fleetmap {

// Weighted visibility counters of one transmitter in one hexagon:
// W_Y (seen) and W_N (not seen), eqs. 3.9 and 3.10.
struct TxCounters {
  TransmitterId id = 0;
  double seen = 0.0;      // W_Y
  double not_seen = 0.0;  // W_N

  friend bool operator==(const TxCounters&, const TxCounters&) = default;
};

// The hexagon visibility map M of eqs. 3.1 and 3.2: for every visited
// hexagon, the weighted counters of every transmitter observed there.
//
// Cells are stored densely in insertion order (iteration is deterministic and
// cache friendly) with a hash index from the 64-bit cell key, so look-up is
// O(1) expected. Counters of a cell are kept sorted by transmitter id.
//
// Up to kInlineCounters counters live inside the cell (a cell is then 400
// bytes); more go to one heap block per cell. 16 covers the maps fleetmap
// makes and merges (the symmetric room's 7 transmitters, the fleet
// benchmark's 16) without an allocation per cell, which copies, transforms,
// decoded DDS samples and the merger's shares would otherwise pay: with 4,
// the merger's update of a 10^4-cell map of 16 transmitters took 30 % longer,
// the fleet's end-to-end p50 ~50 % and Channel-SLAM ~30 % (docs/BENCHMARKS.md,
// 2026-12-14). A map of 10^5 cells x 32 transmitters takes ~114 MiB instead
// of ~86 MiB.
class VisibilityMap {
 public:
  static constexpr std::size_t kInlineCounters = 16;
  using Counters = absl::InlinedVector<TxCounters, kInlineCounters>;
  struct Cell {
    // User-provided, so that a new cell is not zero-filled first: only the
    // counters' size is set, not their 384-byte inline buffer.
    Cell() {}  // NOLINT(modernize-use-equals-default)
    explicit Cell(HexCell c) : cell(c) {}

    HexCell cell;
    Counters counters;
  };

  explicit VisibilityMap(double hex_side_m);

  const HexGrid& grid() const { return grid_; }
  double hex_side_m() const { return grid_.side_m(); }

  // Adds seen / not_seen (finite, >= 0) to the counters of transmitter id in
  // cell, creating either as needed.
  void Add(HexCell cell, TransmitterId id, double seen, double not_seen);
  // Adds the counters of one cell at once (sorted by id, ids unique; each
  // finite and >= 0): one look-up for the cell instead of one per counter.
  void AddCounters(HexCell cell, std::span<const TxCounters> sorted);

  // The cell, or nullptr when it holds no counters.
  const Cell* Find(HexCell cell) const;
  // Index into cells() of the cell with this key, or -1.
  std::int64_t IndexOf(std::uint64_t cell_key) const {
    const auto it = index_.find(cell_key);
    return it == index_.end() ? -1 : static_cast<std::int64_t>(it->second);
  }
  // The counters of transmitter id in cell, if any.
  std::optional<TxCounters> Counter(HexCell cell, TransmitterId id) const;

  // Cells of large maps sit in 2 MiB pages where the kernel gives them
  // (HugePageAllocator): a 10^5-cell map is 40 MB, and the merger decodes,
  // moves and sums maps of that size on every update; in 4 KiB pages their
  // first touch cost more than the work (docs/BENCHMARKS.md, issue 4).
  using CellStore = std::vector<Cell, HugePageAllocator<Cell>>;
  const CellStore& cells() const { return cells_; }
  std::size_t num_cells() const { return cells_.size(); }
  bool empty() const { return cells_.empty(); }
  void Reserve(std::size_t num_cells);
  // Heap and inline bytes held by the cells, counters and index (capacity,
  // not size), for sizing deployments.
  std::size_t ApproximateMemoryBytes() const;

  // Sum of W_Y and of W_N over all cells, per transmitter id.
  std::map<TransmitterId, std::pair<double, double>> Totals() const;

  // Adds every counter of other (same hex size) to this map: eqs. 3.15 and
  // 3.16 for common cells, a plain copy for the others.
  void AddMap(const VisibilityMap& other);
  // Takes back an earlier AddMap(other): subtracts every counter of other
  // (each must be present), clamps what rounding leaves below zero to zero,
  // and drops counters left at (0, 0) and cells left without counters.
  // Floating-point sums are not associative, so ((a + b) - b) may differ from
  // a in the last bits: for provisional sums (the merger's fast path); a sum
  // that must be reproducible is made afresh with AddMap.
  void SubtractMap(const VisibilityMap& other);
  // An operand of AddMoved, SubtractMoved and ReplaceMoved: the map that
  // TransformAndRename(*source, *target_from_source, *new_from_old) builds
  // (source.RenameTransmitters(*new_from_old) when target_from_source is
  // null), without building it. The merger's shares of its sum are these:
  // built, a share was another map of the agent map's size written and read
  // again on every update (docs/merger.md).
  struct Moved {
    const VisibilityMap* source = nullptr;
    const Rigid2d* target_from_source = nullptr;  // null: every cell stays where it is
    const absl::flat_hash_map<TransmitterId, TransmitterId>* new_from_old = nullptr;
    // Landings(*this) made before (a share whose map and transform did not
    // change lands where it landed), or null: made where needed.
    const std::vector<HexCell>* landed = nullptr;
  };
  // The hexagon of this map's grid each cell of part.source lands in, in
  // source order (part.landed ignored).
  std::vector<HexCell> Landings(const Moved& part) const;
  // Adds the moved map: each source cell's renamed counters to the hexagon
  // its centre lands in (3.3.2, eqs. 3.15, 3.16), one source cell after the
  // other in source order. Where several land in one hexagon they are added
  // one by one, not summed first as TransformAndRename sums them: the same
  // sum up to rounding, and a pure function of the maps.
  void AddMoved(const Moved& part);
  // Takes back an earlier AddMoved(part) of the same maps: subtracts each
  // source cell's counters from its landing hexagon, clamps what rounding
  // leaves below zero to zero and drops counters left at (0, 0). Subtracting
  // one by one what was added one by one can take a counter to zero before
  // its last part (rounding), so a counter or cell already gone is skipped,
  // not an error. Cells left without counters are removed. For provisional
  // sums (the merger's fast path): a sum that must be reproducible is made
  // afresh with AddMoved.
  void SubtractMoved(const Moved& part);
  // SubtractMoved(old_part) then AddMoved(new_part), except that a cell the
  // subtraction empties and the addition refills keeps its place.
  void ReplaceMoved(const Moved& old_part, const Moved& new_part);

  // A copy with transmitter ids renamed through new_from_old (which must be
  // injective on the ids present); ids not in it are dropped.
  VisibilityMap RenameTransmitters(
      const absl::flat_hash_map<TransmitterId, TransmitterId>& new_from_old) const;

  friend bool operator==(const VisibilityMap& a, const VisibilityMap& b);

 private:
  friend VisibilityMap TransformAndRename(
      const VisibilityMap& source, const Rigid2d& target_from_source,
      const absl::flat_hash_map<TransmitterId, TransmitterId>& new_from_old);
  friend VisibilityMap TransformVisibilityMap(const VisibilityMap& source,
                                              const Rigid2d& target_from_source);

  // A map of source's hex size with every cell of source at move(cell), its
  // counters renamed through new_from_old (ids not in it dropped; null: kept
  // as they are); cells landing in one hexagon are accumulated. Defined and
  // used in visibility_map.cc only.
  template <typename Move>
  static VisibilityMap MoveCells(
      const VisibilityMap& source, Move move,
      const absl::flat_hash_map<TransmitterId, TransmitterId>* new_from_old);

  Cell& FindOrCreate(HexCell cell);
  // Asks the CPU to fetch this map's cell, if it has it: AddMap and
  // SubtractMap visit another map's cells in that map's order, which is
  // random in this one's memory, and wait on memory for each cell without
  // it (docs/BENCHMARKS.md, issue 4). Only a hint: nothing changes.
  void Prefetch(HexCell cell) const;
  static constexpr std::size_t kPrefetchAhead = 8;
  // AddCounters without the check of the values: for counters taken from a
  // VisibilityMap, which holds only finite counters >= 0.
  void AddValidCounters(HexCell cell, std::span<const TxCounters> sorted);
  // The work of AddValidCounters on a cell's counters (empty for a new cell).
  static void AddValidCountersTo(Counters& counters, std::span<const TxCounters> sorted);
  // Subtracts the sorted counters from counters, clamps at zero and drops
  // counters left at (0, 0). A counter of sorted that counters lacks is an
  // error when required, else skipped.
  static void SubtractCounters(Counters& counters, std::span<const TxCounters> sorted,
                               bool required);
  // SubtractMap's work on one cell, which must be in this map with every
  // counter of sorted; removes the cell if it is left empty.
  void SubtractCellAt(HexCell cell, std::span<const TxCounters> sorted);
  // Removes the cell at `found` in index_: the last cell takes its slot.
  using IndexIterator = absl::flat_hash_map<std::uint64_t, std::uint32_t>::iterator;
  void RemoveCell(IndexIterator found);
  // SubtractMoved's subtraction, leaving emptied cells in place and their
  // keys in *emptied; then the ones still empty removed by RemoveIfEmpty.
  void SubtractMovedKeepingCells(const Moved& part, std::vector<std::uint64_t>* emptied);
  void RemoveIfEmpty(std::span<const std::uint64_t> keys);
  // Subtracts counters from the cell `landed`, as SubtractMoved does (what
  // is gone is skipped); an emptied cell stays, its key added to *emptied.
  void SubtractLanded(HexCell landed, std::span<const TxCounters> counters,
                      std::vector<std::uint64_t>* emptied);
  // part.landed, or Landings(part) made into scratch.
  std::span<const HexCell> LandingsOf(const Moved& part, std::vector<HexCell>& scratch) const;

  HexGrid grid_;
  CellStore cells_;
  absl::flat_hash_map<std::uint64_t, std::uint32_t> index_;
};

// Moves a visibility map on the fixed grid (3.3.2): the centre of every source
// hexagon is rotated and translated by target_from_source, and its counters
// are added to the hexagon of the same grid in which the centre falls; cells
// landing in the same hexagon are accumulated. Counter totals are preserved.
// Expected O(N_hex) (the thesis' nested loop is O(N_hex^2), 4.3.2).
VisibilityMap TransformVisibilityMap(const VisibilityMap& source,
                                     const Rigid2d& target_from_source);

// TransformVisibilityMap(source, target_from_source).RenameTransmitters(
// new_from_old) in one pass, building one map instead of two.
VisibilityMap TransformAndRename(
    const VisibilityMap& source, const Rigid2d& target_from_source,
    const absl::flat_hash_map<TransmitterId, TransmitterId>& new_from_old);

// The area-weighted mean of source on the same grid after a rigid move (ours,
// not the thesis': docs/method.md, "The area-weighted move"). Every source
// hexagon is moved as a polygon (AreaSharer, core/hexgrid/hex_overlap.h);
// a target hexagon gets, per transmitter, the mean of the counters of the
// source hexagons that hold that transmitter, each weighted by the share of
// the target's area it covers, where together they cover at least
// min_coverage of it (elsewhere the target gets no counter of that
// transmitter). It does not preserve counter totals: it says what source saw
// where, for comparison (the check stage's area_weighted_move), and the
// combination of 3.3.2 step 4 (eqs. 3.15, 3.16) keeps TransformVisibilityMap.
// Without a rotation or translation it returns source unchanged.
VisibilityMap AreaWeightedMove(const VisibilityMap& source, const Rigid2d& target_from_source,
                               double min_coverage = 0.5);

}  // namespace fleetmap

#endif  // FLEETMAP_CORE_VISIBILITY_VISIBILITY_MAP_H_

#include "bench/thesis_check_stage.h"

#include <cmath>

#include "core/hexgrid/cell_mover.h"

namespace fleetmap::bench {
namespace {

const TxCounters* FindCounter(const std::vector<TxCounters>& counters, TransmitterId id) {
  for (const TxCounters& t : counters) {
    if (t.id == id) return &t;
  }
  return nullptr;
}

}  // namespace

ListHexMap ToList(const VisibilityMap& map) {
  ListHexMap list;
  list.reserve(map.num_cells());
  for (const auto& cell : map.cells()) {
    list.push_back(
        {cell.cell, std::vector<TxCounters>(cell.counters.begin(), cell.counters.end())});
  }
  return list;
}

ListHexMap ThesisTransform(const ListHexMap& prior, const HexGrid& grid,
                           const Rigid2d& user_from_prior) {
  ListHexMap moved;
  const CellMover mover(grid, user_from_prior);  // centre moved and rounded as everywhere
  for (const ListHexagon& hex : prior) {
    const HexCell target = mover.Land(grid.CellCenter(hex.cell));
    ListHexagon* existing = nullptr;
    for (ListHexagon& m : moved) {  // the inner loop of 4.3.2
      if (m.cell == target) {
        existing = &m;
        break;
      }
    }
    if (existing == nullptr) {
      moved.push_back({target, hex.counters});
      continue;
    }
    for (const TxCounters& t : hex.counters) {
      bool added = false;
      for (TxCounters& e : existing->counters) {
        if (e.id == t.id) {
          e.seen += t.seen;
          e.not_seen += t.not_seen;
          added = true;
          break;
        }
      }
      if (!added) existing->counters.push_back(t);
    }
  }
  return moved;
}

VisibilityMismatch ThesisCompare(const ListHexMap& user, const ListHexMap& prior_in_user,
                                 std::span<const Association> associations, double h_threshold) {
  VisibilityMismatch result;
  const FixedThreshold threshold(h_threshold);
  for (const ListHexagon& u : user) {
    for (const ListHexagon& p : prior_in_user) {  // N_hex,u * N_hex,p
      if (!(u.cell == p.cell)) continue;
      HexagonComparison hexagon;
      for (const Association& a : associations) {
        hexagon.AddPair(FindCounter(u.counters, a.user_id), FindCounter(p.counters, a.prior_id),
                        threshold);
      }
      hexagon.CountInto(result);
    }
  }
  return result;
}

}  // namespace fleetmap::bench

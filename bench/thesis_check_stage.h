#ifndef FLEETMAP_BENCH_THESIS_CHECK_STAGE_H_
#define FLEETMAP_BENCH_THESIS_CHECK_STAGE_H_

#include <span>
#include <vector>

#include "core/common/association.h"
#include "core/transform/rigid2d.h"
#include "core/visibility/visibility_map.h"
#include "core/visibility/visibility_metric.h"

namespace fleetmap::bench {

// The check stage as the thesis describes and measures it (4.3.2), kept as a
// baseline for the benchmarks: hexagon maps as plain lists, the prior map
// transformed with a nested loop that looks every moved hexagon up in the
// growing transformed list (O(N_hex,p^2)), then every user hexagon compared
// with every transformed prior hexagon (O(N_hex,u * N_hex,p)). It computes
// the same V_ratio as fleetmap's check stage (a test checks this); unlike
// the thesis it does not also build the combined map in the loop, which only
// makes the baseline faster.
struct ListHexagon {
  HexCell cell;
  std::vector<TxCounters> counters;
};
using ListHexMap = std::vector<ListHexagon>;

ListHexMap ToList(const VisibilityMap& map);

// Transformation with the nested loop of 4.3.2.
ListHexMap ThesisTransform(const ListHexMap& prior, const HexGrid& grid,
                           const Rigid2d& user_from_prior);

// Comparison with the nested loop of 4.3.2 (eqs. 3.11, 3.12, 3.14), with
// fleetmap's rule for pairs without evidence.
VisibilityMismatch ThesisCompare(const ListHexMap& user, const ListHexMap& prior_in_user,
                                 std::span<const Association> associations, double h_threshold);

}  // namespace fleetmap::bench

#endif  // FLEETMAP_BENCH_THESIS_CHECK_STAGE_H_

#include "core/visibility/visibility_metric.h"

#include <cmath>

namespace fleetmap {

double HexRatio(double seen, double not_seen) {
  const double total = seen + not_seen;
  if (total <= 0.0) return 0.5;                   // limit of eq. 3.12 as W_Y + W_N -> 0
  const double alpha = 1.0 / total;               // eq. 3.13
  return (seen + alpha / 2.0) / (total + alpha);  // eq. 3.12
}

VisibilityMismatch ComputeVisibilityMismatch(const VisibilityMap& user,
                                             const VisibilityMap& prior_in_user,
                                             std::span<const Association> associations,
                                             double h_threshold) {
  VisibilityMismatch result;
  for (const VisibilityMap::Cell& cell : prior_in_user.cells()) {
    if (user.Find(cell.cell) == nullptr) continue;
    bool compared = false;
    bool marked = false;
    for (const Association& a : associations) {
      const auto u = user.Counter(cell.cell, a.user_id);
      const auto p = prior_in_user.Counter(cell.cell, a.prior_id);
      if (!u || !p || u->seen + u->not_seen <= 0.0 || p->seen + p->not_seen <= 0.0) continue;
      compared = true;
      // Eq. 3.14: the hexagon stays unmarked only if every pair agrees.
      if (!(std::abs(HexRatio(u->seen, u->not_seen) - HexRatio(p->seen, p->not_seen)) <
            h_threshold)) {
        marked = true;
      }
    }
    if (compared) {
      ++result.n_common;
      if (marked) ++result.n_marked;
    }
  }
  return result;
}

}  // namespace fleetmap

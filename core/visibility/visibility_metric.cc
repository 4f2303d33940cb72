#include "core/visibility/visibility_metric.h"

#include <algorithm>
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
  const FixedThreshold threshold(h_threshold);
  for (const VisibilityMap::Cell& cell : prior_in_user.cells()) {
    if (user.Find(cell.cell) == nullptr) continue;
    HexagonComparison hexagon;
    for (const Association& a : associations) {
      const auto u = user.Counter(cell.cell, a.user_id);
      const auto p = prior_in_user.Counter(cell.cell, a.prior_id);
      hexagon.AddPair(u ? &*u : nullptr, p ? &*p : nullptr, threshold);
    }
    hexagon.CountInto(result);
  }
  return result;
}

}  // namespace fleetmap

#include "core/visibility/visibility_metric.h"

#include <algorithm>
#include <cmath>

namespace fleetmap {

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

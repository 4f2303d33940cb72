#include "core/visibility/visibility_metric.h"

#include <algorithm>
#include <cmath>

namespace fleetmap {
namespace {

// The comparison of every prior hexagon that lands on a user hexagon, one
// associated pair at a time (add_pair(hexagon, user counters, prior
// counters), either may be nullptr).
template <typename AddPair>
VisibilityMismatch Compare(const VisibilityMap& user, const VisibilityMap& prior_in_user,
                           std::span<const Association> associations, AddPair add_pair) {
  VisibilityMismatch result;
  for (const VisibilityMap::Cell& cell : prior_in_user.cells()) {
    if (user.Find(cell.cell) == nullptr) continue;
    HexagonComparison hexagon;
    for (const Association& a : associations) {
      const auto u = user.Counter(cell.cell, a.user_id);
      const auto p = prior_in_user.Counter(cell.cell, a.prior_id);
      add_pair(hexagon, u ? &*u : nullptr, p ? &*p : nullptr);
    }
    hexagon.CountInto(result);
  }
  return result;
}

// log B(x, y).
double LogBeta(double x, double y) { return std::lgamma(x) + std::lgamma(y) - std::lgamma(x + y); }

}  // namespace

void HexagonComparison::AddPairByTest(const TxCounters* user, const TxCounters* prior,
                                      const FixedThreshold& threshold, double bayes_factor) {
  const bool was_marked = marked;
  AddPair(user, prior, threshold);
  marked = was_marked;
  const bool takes_part = user != nullptr && prior != nullptr &&
                          user->seen + user->not_seen > 0.0 && prior->seen + prior->not_seen > 0.0;
  if (takes_part && LogVisibilityBayesFactor(*user, *prior) >= std::log(bayes_factor)) {
    marked = true;
  }
}

double LogVisibilityBayesFactor(const TxCounters& user, const TxCounters& prior) {
  const double a1 = user.seen + 0.5, b1 = user.not_seen + 0.5;
  const double a2 = prior.seen + 0.5, b2 = prior.not_seen + 0.5;
  return LogBeta(a1, b1) + LogBeta(a2, b2) - LogBeta(a1 + a2 - 0.5, b1 + b2 - 0.5) -
         LogBeta(0.5, 0.5);
}

VisibilityMismatch ComputeVisibilityMismatch(const VisibilityMap& user,
                                             const VisibilityMap& prior_in_user,
                                             std::span<const Association> associations,
                                             double h_threshold) {
  const FixedThreshold threshold(h_threshold);
  return Compare(user, prior_in_user, associations,
                 [&threshold](HexagonComparison& hexagon, const TxCounters* u,
                              const TxCounters* p) { hexagon.AddPair(u, p, threshold); });
}

VisibilityMismatch ComputeVisibilityMismatchByTest(const VisibilityMap& user,
                                                   const VisibilityMap& prior_in_user,
                                                   std::span<const Association> associations,
                                                   double h_threshold, double bayes_factor) {
  const FixedThreshold threshold(h_threshold);
  return Compare(user, prior_in_user, associations,
                 [&threshold, bayes_factor](HexagonComparison& hexagon, const TxCounters* u,
                                            const TxCounters* p) {
                   hexagon.AddPairByTest(u, p, threshold, bayes_factor);
                 });
}

}  // namespace fleetmap

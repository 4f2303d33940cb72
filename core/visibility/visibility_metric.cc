#include "core/visibility/visibility_metric.h"

#include <algorithm>
#include <cmath>

#include "core/common/result.h"

namespace fleetmap {
namespace {

// The comparison of every prior hexagon that lands on a user hexagon, one
// associated pair at a time (add_pair(hexagon, cell, association, user
// counters, prior counters, flipped), either counter may be nullptr;
// flipped: usually_unseen holds a nonzero entry for the association).
template <typename AddPair>
VisibilityMismatch Compare(const VisibilityMap& user, const VisibilityMap& prior_in_user,
                           std::span<const Association> associations,
                           std::span<const std::uint8_t> usually_unseen, AddPair add_pair) {
  FLEETMAP_CHECK(usually_unseen.empty() || usually_unseen.size() == associations.size(),
                 "usually_unseen needs one entry per association");
  VisibilityMismatch result;
  for (const VisibilityMap::Cell& cell : prior_in_user.cells()) {
    if (user.Find(cell.cell) == nullptr) continue;
    HexagonComparison hexagon;
    for (std::size_t k = 0; k < associations.size(); ++k) {
      const Association& a = associations[k];
      const auto u = user.Counter(cell.cell, a.user_id);
      const auto p = prior_in_user.Counter(cell.cell, a.prior_id);
      add_pair(hexagon, cell.cell, a, u ? &*u : nullptr, p ? &*p : nullptr,
               !usually_unseen.empty() && usually_unseen[k] != 0);
    }
    hexagon.CountInto(result);
  }
  return result;
}

// log B(x, y).
double LogBeta(double x, double y) { return std::lgamma(x) + std::lgamma(y) - std::lgamma(x + y); }

}  // namespace

double LogVisibilityBayesFactor(const TxCounters& user, const TxCounters& prior) {
  const double a1 = user.seen + 0.5, b1 = user.not_seen + 0.5;
  const double a2 = prior.seen + 0.5, b2 = prior.not_seen + 0.5;
  return LogBeta(a1, b1) + LogBeta(a2, b2) - LogBeta(a1 + a2 - 0.5, b1 + b2 - 0.5) -
         LogBeta(0.5, 0.5);
}

absl::flat_hash_map<TransmitterId, double> SeenShares(const VisibilityMap& map) {
  absl::flat_hash_map<TransmitterId, std::pair<std::uint32_t, std::uint32_t>> counts;
  for (const VisibilityMap::Cell& cell : map.cells()) {
    for (const TxCounters& c : cell.counters) {
      auto& [seen, with_evidence] = counts[c.id];
      with_evidence += c.seen + c.not_seen > 0.0;
      seen += CountsAsSeen(c);
    }
  }
  absl::flat_hash_map<TransmitterId, double> shares;
  for (const auto& [id, count] : counts) shares[id] = BaseRate(count.first, count.second);
  return shares;
}

namespace {

// A transmitter's share in SeenShares' result; 1 (seen everywhere, so never
// usually unseen) where the map holds no evidence of it.
double ShareOf(const absl::flat_hash_map<TransmitterId, double>& shares, TransmitterId id) {
  const auto it = shares.find(id);
  return it == shares.end() ? 1.0 : it->second;
}

}  // namespace

double SeenShare(const VisibilityMap& map, TransmitterId id) {
  return ShareOf(SeenShares(map), id);
}

std::vector<std::uint8_t> UsuallyUnseenPairs(
    const absl::flat_hash_map<TransmitterId, double>& user_shares,
    const absl::flat_hash_map<TransmitterId, double>& prior_shares,
    std::span<const Association> associations) {
  std::vector<std::uint8_t> out;
  out.reserve(associations.size());
  for (const Association& a : associations) {
    out.push_back(
        UsuallyUnseen(ShareOf(user_shares, a.user_id), ShareOf(prior_shares, a.prior_id)));
  }
  return out;
}

std::vector<std::uint8_t> UsuallyUnseenPairs(const VisibilityMap& user, const VisibilityMap& prior,
                                             std::span<const Association> associations) {
  return UsuallyUnseenPairs(SeenShares(user), SeenShares(prior), associations);
}

VisibilityMismatch ComputeVisibilityMismatch(const VisibilityMap& user,
                                             const VisibilityMap& prior_in_user,
                                             std::span<const Association> associations,
                                             double h_threshold,
                                             std::span<const std::uint8_t> usually_unseen) {
  const FixedThreshold threshold(h_threshold);
  return Compare(user, prior_in_user, associations, usually_unseen,
                 [&threshold](HexagonComparison& hexagon, HexCell, const Association&,
                              const TxCounters* u, const TxCounters* p,
                              bool flipped) { hexagon.AddPair(u, p, threshold, flipped); });
}

VisibilityMismatch ComputeVisibilityMismatch(const VisibilityMap& user,
                                             const VisibilityMap& prior_in_user,
                                             std::span<const Association> associations,
                                             const MismatchRule& rule,
                                             std::span<const std::uint8_t> usually_unseen) {
  const FixedThreshold threshold(rule.h_threshold);
  const double log_factor = rule.bayes_factor ? std::log(*rule.bayes_factor) : 0.0;
  // Whether counters u and p (both with evidence) disagree.
  const auto disagree = [&](const TxCounters& u, const TxCounters& p) {
    if (rule.bayes_factor) return LogVisibilityBayesFactor(u, p) >= log_factor;
    const int u_h = FixedHexRatio(u.seen, u.not_seen), p_h = FixedHexRatio(p.seen, p.not_seen);
    return std::abs(u_h - p_h) >= threshold.marked_from;
  };
  const auto evidence = [](const VisibilityMap& map, HexCell cell,
                           TransmitterId id) -> std::optional<TxCounters> {
    auto c = map.Counter(cell, id);
    if (c && c->seen + c->not_seen <= 0.0) c.reset();
    return c;
  };
  const int k = rule.tolerance_rings;
  return Compare(
      user, prior_in_user, associations, usually_unseen,
      [&](HexagonComparison& hexagon, HexCell cell, const Association& a, const TxCounters* u,
          const TxCounters* p, bool flipped) {
        const FixedRatio u_h = u ? FixedHexRatio(u->seen, u->not_seen) : kNoEvidence;
        const FixedRatio p_h = p ? FixedHexRatio(p->seen, p->not_seen) : kNoEvidence;
        const bool takes_part = u_h != kNoEvidence && p_h != kNoEvidence;
        bool pair_marked = takes_part && disagree(*u, *p);
        // Every hexagon within k rings, the others' counters against ours.
        for (int dq = -k; dq <= k && pair_marked; ++dq) {
          for (int dr = std::max(-k, -dq - k); dr <= std::min(k, -dq + k); ++dr) {
            if (dq == 0 && dr == 0) continue;
            const HexCell near{cell.q + dq, cell.r + dr};
            const auto u_near = evidence(user, near, a.user_id);
            const auto p_near = evidence(prior_in_user, near, a.prior_id);
            if ((u_near && !disagree(*u_near, *p)) || (p_near && !disagree(*u, *p_near))) {
              pair_marked = false;
              break;
            }
          }
        }
        hexagon.AddJudgedPair(u_h, p_h, threshold, pair_marked, flipped);
      });
}

VisibilityMismatch ComputeVisibilityMismatchByTest(const VisibilityMap& user,
                                                   const VisibilityMap& prior_in_user,
                                                   std::span<const Association> associations,
                                                   double h_threshold, double bayes_factor) {
  return ComputeVisibilityMismatch(
      user, prior_in_user, associations,
      MismatchRule{.h_threshold = h_threshold, .bayes_factor = bayes_factor, .tolerance_rings = 0});
}

}  // namespace fleetmap

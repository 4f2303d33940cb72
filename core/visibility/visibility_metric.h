#ifndef FLEETMAP_CORE_VISIBILITY_VISIBILITY_METRIC_H_
#define FLEETMAP_CORE_VISIBILITY_VISIBILITY_METRIC_H_

#include <algorithm>
#include <cstdint>
#include <optional>
#include <span>
#include <vector>

#include <absl/container/flat_hash_map.h>

#include "core/common/association.h"
#include "core/visibility/visibility_map.h"

namespace fleetmap {

// Hexagon visibility ratio H_ratio of eq. 3.12 with the reliability term
// alpha = 1 / (W_Y + W_N) of eq. 3.13: an estimate of the probability that
// the transmitter is visible in the hexagon, pulled towards 1/2 when the
// hexagon was visited only a few times.
//
// With alpha substituted, H = (W_Y * W + 1/2) / (W^2 + 1), W = W_Y + W_N, which
// is continuous at W = 0 with value 1/2; that value is returned for
// W_Y + W_N = 0 ("nothing known"). Such a pair never takes part in the
// comparison of eq. 3.14 (see ComputeVisibilityMismatch).
inline double HexRatio(double seen, double not_seen) {
  const double total = seen + not_seen;
  if (total <= 0.0) return 0.5;                   // limit of eq. 3.12 as W_Y + W_N -> 0
  const double alpha = 1.0 / total;               // eq. 3.13
  return (seen + alpha / 2.0) / (total + alpha);  // eq. 3.12
}

// Outcome of the visibility mismatch metric of 3.2.
struct VisibilityMismatch {
  int n_common = 0;  // N_hex,common: hexagons compared (see below)
  int n_marked = 0;  // N_hex,marked: compared hexagons failing eq. 3.14
  // Compared hexagons where some taking-part pair has H < 1 - h_threshold in
  // either map: a transmitter (partly) not seen there. Only such hexagons
  // can tell apart candidates that permute transmitters seen everywhere (a
  // symmetric layout); ours, not the thesis' (docs/method.md). For a pair
  // judged against its base rate and usually unseen (UsuallyUnseen), the
  // other way round: H > h_threshold in either map, the transmitter (partly)
  // seen there.
  int n_informative = 0;
  // Compared hexagons where some taking-part pair holds both maps' own
  // counters (observed there), not a ratio inferred along rays
  // (MatchingOptions::ray_reach_m, RayInference): the overlap the two maps
  // actually share. Ours (docs/method.md, "Observed overlap with rays");
  // without rays every compared hexagon is observed, so it equals n_common.
  int n_observed = 0;

  // V_ratio of eq. 3.11; empty when no hexagon could be compared.
  std::optional<double> v_ratio() const {
    if (n_common == 0) return std::nullopt;
    return static_cast<double>(n_marked) / n_common;
  }
  friend bool operator==(const VisibilityMismatch&, const VisibilityMismatch&) = default;
};

// H ratios as eq. 3.14 compares them: 16-bit fixed point, H -> round(H *
// kFixedRatioOne), with kNoEvidence for a pair without counters (W_Y + W_N
// <= 0). Decision (docs/method.md): the comparison is made in integers so
// that it is exact and the same on every platform and in every
// implementation (the direct one, the fused evaluator, the thesis baseline);
// a tie |H_u - H_p| = H_threshold is then decided by integers, not by the
// rounding of a double subtraction. The resolution, 1/65534 = 1.5e-5 in H,
// is far below any difference of visibility the metric can mean.
using FixedRatio = std::uint16_t;
inline constexpr FixedRatio kFixedRatioOne = 65534;
inline constexpr FixedRatio kNoEvidence = 65535;

// h in [0, 1].
inline FixedRatio ToFixedRatio(double h) {
  return static_cast<FixedRatio>(h * kFixedRatioOne + 0.5);
}
// HexRatio(seen, not_seen) in fixed point, or kNoEvidence if seen +
// not_seen <= 0.
inline FixedRatio FixedHexRatio(double seen, double not_seen) {
  return seen + not_seen > 0.0 ? ToFixedRatio(HexRatio(seen, not_seen)) : kNoEvidence;
}

// The value of a pair whose informativeness is judged upside down (a usually
// unseen transmitter, UsuallyUnseen): 1 - H, with kNoEvidence kept (in 16-bit
// arithmetic kFixedRatioOne - kNoEvidence wraps to kNoEvidence, which the
// vector loops rely on). |H_u - H_p| is the same for the flipped pair.
inline FixedRatio Flipped(FixedRatio h) {
  return h == kNoEvidence ? kNoEvidence : static_cast<FixedRatio>(kFixedRatioOne - h);
}
static_assert(static_cast<FixedRatio>(kFixedRatioOne - kNoEvidence) == kNoEvidence);

// Whether a fixed-point ratio counts as "seen" for a transmitter's base
// rate: some evidence (not kNoEvidence) and H >= 1/2.
inline bool SeenRatio(FixedRatio h) { return h != kNoEvidence && h >= ToFixedRatio(0.5); }
// The same for counters (W_Y + W_N > 0 and H >= 1/2).
inline bool CountsAsSeen(const TxCounters& c) {
  return SeenRatio(FixedHexRatio(c.seen, c.not_seen));
}
// A base rate from its counts: seen of with_evidence hexagons, 1 when none
// holds evidence.
inline double BaseRate(std::uint32_t seen, std::uint32_t with_evidence) {
  return with_evidence > 0 ? static_cast<double>(seen) / with_evidence : 1.0;
}

// The base rate of a transmitter in a map: the share of the hexagons with
// evidence for it (W_Y + W_N > 0) where it counts as seen (CountsAsSeen); 1
// when no hexagon holds evidence.
double SeenShare(const VisibilityMap& map, TransmitterId id);
// SeenShare of every transmitter of the map, in one pass.
absl::flat_hash_map<TransmitterId, double> SeenShares(const VisibilityMap& map);

// Decision (ours, not the thesis': docs/method.md, informative_by_base_rate):
// an associated pair is usually unseen when its two maps' base rates
// (SeenShare) average below one half. Agreement on "not seen" of such a
// transmitter is what both maps show almost everywhere, so it tells
// candidates apart no better than agreement on "seen" of a transmitter seen
// everywhere; for such a pair a hexagon is informative where the transmitter
// is (partly) seen instead.
inline bool UsuallyUnseen(double user_share, double prior_share) {
  return user_share + prior_share < 1.0;
}

// UsuallyUnseen for every association (1: usually unseen), from the base
// rates of the user map and of the prior map (either frame: moving a map
// does not change its counters).
std::vector<std::uint8_t> UsuallyUnseenPairs(const VisibilityMap& user, const VisibilityMap& prior,
                                             std::span<const Association> associations);
// The same from base rates computed before (SeenShares; an id missing from
// them has a base rate of 1), for many candidates of one pair of maps.
std::vector<std::uint8_t> UsuallyUnseenPairs(
    const absl::flat_hash_map<TransmitterId, double>& user_shares,
    const absl::flat_hash_map<TransmitterId, double>& prior_shares,
    std::span<const Association> associations);

// H_threshold in fixed point: a pair is marked when |H_u - H_p| >=
// H_threshold (eq. 3.14), and informative when min(H_u, H_p) < 1 -
// H_threshold (for a flipped pair: max(H_u, H_p) > H_threshold).
struct FixedThreshold {
  explicit FixedThreshold(double h_threshold)
      : marked_from(ToFixedRatio(h_threshold)), informative_below(kFixedRatioOne - marked_from) {}
  int marked_from;
  int informative_below;
};

// The comparison of one common hexagon (3.2, eq. 3.14), fed one associated
// transmitter pair at a time: a pair takes part only if both maps hold
// counters for it with W_Y + W_N > 0; the hexagon is compared if any pair
// takes part and marked if any taking-part pair has |H_u - H_p| >=
// h_threshold. Every implementation of the metric uses it, so the rule is
// stated once.
struct HexagonComparison {
  bool compared = false;
  bool marked = false;
  bool informative = false;

  // user or prior may be nullptr (no counters for the transmitter).
  // flipped: the pair is usually unseen (UsuallyUnseen) and judged so.
  void AddPair(const TxCounters* user, const TxCounters* prior, const FixedThreshold& threshold,
               bool flipped = false) {
    AddPair(user == nullptr ? kNoEvidence : FixedHexRatio(user->seen, user->not_seen),
            prior == nullptr ? kNoEvidence : FixedHexRatio(prior->seen, prior->not_seen), threshold,
            flipped);
  }
  // The rule itself, on fixed-point ratios (kNoEvidence takes no part).
  void AddPair(FixedRatio user, FixedRatio prior, const FixedThreshold& threshold,
               bool flipped = false) {
    const int difference = user > prior ? user - prior : prior - user;
    AddJudgedPair(user, prior, threshold, difference >= threshold.marked_from, flipped);
  }
  // A pair whose disagreement another rule judged (pair_marked): it takes
  // part and is informative as by eq. 3.14's rule (on Flipped ratios when
  // flipped), and marks the hexagon when it takes part and pair_marked.
  // Bitwise, without branches: this runs for every pair of every common
  // hexagon of every candidate.
  void AddJudgedPair(FixedRatio user, FixedRatio prior, const FixedThreshold& threshold,
                     bool pair_marked, bool flipped = false) {
    const bool takes_part = (user != kNoEvidence) & (prior != kNoEvidence);
    compared |= takes_part;
    marked |= takes_part & pair_marked;
    const FixedRatio lower = flipped ? Flipped(std::max(user, prior)) : std::min(user, prior);
    informative |= takes_part & (lower < threshold.informative_below);
  }
  // Adds this hexagon to N_common and N_marked.
  void CountInto(VisibilityMismatch& mismatch) const {
    if (!compared) return;
    ++mismatch.n_common;
    ++mismatch.n_observed;  // the direct metric compares counters as given (no rays)
    if (marked) ++mismatch.n_marked;
    if (informative) ++mismatch.n_informative;
  }
};

// The visibility mismatch ratio (3.2, eqs. 3.11 and 3.14) between the user map
// and a prior map already moved into the user frame, over the associated
// transmitter pairs.
//
// Decision (the thesis is silent, docs/method.md): a pair (user j, prior j')
// takes part in a hexagon only if both maps hold evidence for it there
// (W_Y + W_N > 0 in each); with no evidence on one side the pair can neither
// agree nor disagree. A hexagon present in both maps counts as common only if
// at least one pair takes part in it, and it is marked if
// |H_u - H_p| >= h_threshold for any pair taking part (eq. 3.14), compared
// in fixed point (FixedRatio).
//
// usually_unseen, if not empty, holds one entry per association: nonzero
// where the pair's informativeness is judged against its base rate
// (UsuallyUnseenPairs; MatchingOptions::informative_by_base_rate). Marking is
// unchanged by it.
VisibilityMismatch ComputeVisibilityMismatch(const VisibilityMap& user,
                                             const VisibilityMap& prior_in_user,
                                             std::span<const Association> associations,
                                             double h_threshold,
                                             std::span<const std::uint8_t> usually_unseen = {});

// A statistical test on the counters (an idea of issue 3; ours, not the
// thesis'): how much more likely the counters of one transmitter in one
// hexagon of two maps are if the two maps see it with different
// probabilities than if with the same one. Each map's counters (W_Y, W_N) are
// taken as Bernoulli trials of its visibility probability p, with Jeffreys'
// prior Beta(1/2, 1/2) on p; with B the Beta function,
//   BF = B(a1 + 1/2, b1 + 1/2) B(a2 + 1/2, b2 + 1/2)
//        / (B(a1 + a2 + 1/2, b1 + b2 + 1/2) B(1/2, 1/2)),
// a = W_Y, b = W_N (weighted counters, real-valued). Unlike H_ratio's fixed
// threshold it weighs how often each map was there: one visit seen against
// one not seen gives BF = 2, two against two 6, five against five 252, ten
// seen against one not seen 11; agreement lowers it (one seen against one
// seen: 2/3). Returns log BF; both maps must hold counters (W_Y + W_N > 0).
double LogVisibilityBayesFactor(const TxCounters& user, const TxCounters& prior);

// How the direct metric marks a compared hexagon: a pair disagrees when
// |H_u - H_p| >= h_threshold (eq. 3.14) or, with bayes_factor set (> 1), when
// its Bayes factor (LogVisibilityBayesFactor) is at least bayes_factor;
// h_threshold always decides which hexagons are informative.
//
// tolerance_rings (ours, not the thesis': docs/method.md): a SLAM map's
// hexagons sit where its filter believed the user was, 0.3-1.5 m off on our
// maps, and a visibility border crosses hexagons; so with tolerance_rings = k
// > 0 a pair marks hexagon c only if it disagrees there and the disagreement
// survives a shift of either map by up to k hexagons: the prior's counters at
// c disagree with the user's at every hexagon within k rings of c that holds
// evidence for the pair, and the user's counters at c with the prior's at
// every such hexagon. 0: eq. 3.14 as it stands.
struct MismatchRule {
  double h_threshold = 0.4;
  std::optional<double> bayes_factor;
  int tolerance_rings = 0;
};

// ComputeVisibilityMismatch by a MismatchRule: what the check stage computes
// when MatchingOptions ask for the Bayes-factor test or a shift tolerance.
VisibilityMismatch ComputeVisibilityMismatch(const VisibilityMap& user,
                                             const VisibilityMap& prior_in_user,
                                             std::span<const Association> associations,
                                             const MismatchRule& rule,
                                             std::span<const std::uint8_t> usually_unseen = {});

// ComputeVisibilityMismatch with a pair marked when its Bayes factor
// (LogVisibilityBayesFactor) is at least bayes_factor (> 1), instead of
// |H_u - H_p| >= h_threshold; h_threshold still decides which hexagons are
// informative (the MismatchRule {h_threshold, bayes_factor}).
VisibilityMismatch ComputeVisibilityMismatchByTest(const VisibilityMap& user,
                                                   const VisibilityMap& prior_in_user,
                                                   std::span<const Association> associations,
                                                   double h_threshold, double bayes_factor);

}  // namespace fleetmap

#endif  // FLEETMAP_CORE_VISIBILITY_VISIBILITY_METRIC_H_

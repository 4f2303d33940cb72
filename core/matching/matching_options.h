#ifndef FLEETMAP_CORE_MATCHING_MATCHING_OPTIONS_H_
#define FLEETMAP_CORE_MATCHING_MATCHING_OPTIONS_H_

#include <cstddef>
#include <string_view>

#include "core/common/result.h"

namespace fleetmap {

enum class MatchingMethod {
  kStandard,  // thesis 3.3.1.1 (distances between NT transmitters)
  kRotation,  // thesis 3.3.1.2 (anchor association + rotation sweep)
};

std::string_view MatchingMethodName(MatchingMethod method);

// Every tunable of map matching (thesis 3.3). Where the thesis gives a value
// it is the default and cited; where it gives none the choice is explained in
// docs/method.md and measured by `fleetmap eval`.
struct MatchingOptions {
  MatchingMethod method = MatchingMethod::kStandard;
  // Standard method: number of transmitters NT whose inter-distances are
  // compared (3.3.1.1 step 1); the thesis evaluates 2, 3 and 4 (Table 4.1).
  int nt = 3;
  // A transmitter takes part in candidate generation only if the standard
  // deviation of its position along its least certain axis is at most this,
  // metres (3.3.1: "transmitters with high variance ... are not used").
  // Not given by the thesis.
  double reliable_max_std_m = 1.0;
  // Two transmitters are associated when their means lie within this distance
  // after the transform, metres (3.3.1.1 step 4; 3.3.1.2 step 2). Half the
  // 2 m error bound of the success criterion (4.2).
  double association_distance_m = 1.0;
  // Rotation method: step of the 360-degree sweep, degrees (3.3.1.2 step 2).
  double rotation_step_deg = 1.0;
  // Check stage: at most this many candidates are tried, N_list (4.3.1: 30
  // entries sufficed for NT = 3, 24 for NT = 4).
  int max_list_size = 30;
  // Eq. 3.14: a hexagon is marked when, for any associated transmitter, the
  // hexagon ratios of the two maps differ by at least this. A single visit
  // seen vs. not seen differs by 0.5 (eq. 3.12), so the default marks it.
  double h_threshold = 0.4;
  // 3.3.2 step 3: a candidate passes when V_ratio <= this.
  double v_threshold = 0.2;
  // Whether the check stage of 3.3.2 runs at all.
  bool check_stage = true;
  // A candidate whose maps share fewer compared hexagons than this cannot be
  // judged by visibility ("no overlap").
  int min_common_cells = 1;
  // ... and fewer informative ones (VisibilityMismatch::n_informative) than
  // this cannot be judged either: agreement where every transmitter is seen
  // everywhere says nothing about a symmetric layout. 0: the thesis' rule.
  int min_informative_cells = 0;
  // How a hexagon is judged informative for a pair whose transmitter its two
  // maps usually do not see (UsuallyUnseen: seen in fewer than half of their
  // hexagons on average). false: like every pair, where it is (partly) not
  // seen. true (ours, not the thesis': docs/method.md, "Informative against
  // the base rate"): where it is (partly) seen, since agreeing that a rarely
  // seen transmitter is not seen is what any placement shows. Marking is
  // unchanged.
  bool informative_by_base_rate = false;
  // ... and fewer compared hexagons than this fraction of the smaller map's
  // hexagons (rounded up) cannot be judged either: a minimum overlap that
  // grows with the maps (an idea of issue 3, measured in
  // docs/evaluation.md). A handful of agreeing hexagons says little about two
  // maps of hundreds. 0: off (the thesis' rule); in [0, 1].
  double min_common_fraction = 0.0;
  // Thesis 3.3: with no overlap "it is still possible to trust in the match
  // estimated by the original map matching method": the first candidate is
  // accepted when it has no overlap. Later candidates without overlap are
  // never accepted (the classical method's own choice was already refuted).
  bool accept_first_without_overlap = true;
  // Which passing candidate the check stage accepts. The thesis (3.3.2) takes
  // the first of the list with V_ratio <= v_threshold; kBestVisibility checks
  // all max_list_size candidates and takes the one with the lowest V_ratio
  // among those with at least min_common_cells compared hexagons (ties: the
  // earlier in the list), if it passes.
  //
  // kSeparated (ours, not the thesis': docs/method.md) judges candidates by
  // how far their visibility evidence sets them apart instead of by an
  // absolute V_threshold alone: each of the first max_list_size candidates
  // gets the score N_informative - separation_marked_weight * N_marked; the
  // one with the highest score (ties: the earlier) is accepted if its score
  // is at least separation_min_score, it passes the rules above (overlap,
  // informative hexagons, V_ratio <= v_threshold, not outsupported), and
  // every other candidate that puts the prior map more than
  // separation_distance_m elsewhere (FarthestDisplacement) and associates at
  // least as many transmitters scores at least separation_margin less. Why:
  // two SLAM maps placed right still disagree in a quarter or more of their
  // common hexagons (docs/evaluation.md, long walks), so no V_threshold both keeps
  // the right candidate and refuses the wrong ones; the difference between
  // them is what tells. Under both kBestVisibility and kSeparated,
  // accept_first_without_overlap still accepts a first candidate without
  // overlap at once (the shipped configs that use them set it false).
  enum class Selection { kFirstPassing, kBestVisibility, kSeparated };
  Selection selection = Selection::kFirstPassing;
  // kSeparated: the weight of a marked hexagon against an informative one,
  // the least score accepted, the lead over every candidate elsewhere, and
  // how far (m) a candidate must place the prior from the chosen one to
  // count as elsewhere.
  double separation_marked_weight = 3.0;
  double separation_min_score = 3.0;
  double separation_margin = 5.0;
  double separation_distance_m = 2.0;
  // kSeparated: choose the highest score among the candidates that pass the
  // rules above (ties: the one that associates more transmitters, then the
  // earlier) instead of the highest of the whole list, which is accepted
  // only if it passes them itself. A candidate that a rule refuses (most
  // often an unclear association, or one outsupported) then no longer
  // blocks a right one that scores a little lower; the lead over every
  // candidate elsewhere is still asked of the chosen one against all of the
  // list. Ours (docs/evaluation.md, "Selection rules replayed").
  bool separation_among_passing = false;
  // kSeparated: a candidate elsewhere counts against the chosen one (must
  // score separation_margin less) if it associates at least (the chosen
  // one's associations - separation_association_slack) transmitters; 0: at
  // least as many (until 2026-12-25 the only rule); a large value: every
  // candidate elsewhere. Ours (docs/evaluation.md, "Idea tried: the rays'
  // halves, every visit once, and rivals whatever they associate"; the
  // selection study's gamma).
  int separation_association_slack = 0;
  // A candidate is *outsupported* when another candidate among the first
  // max_list_size of the method's list associates more transmitters and puts
  // the prior map's transmitters more than this far from where the candidate
  // puts them (FarthestDisplacement), metres. With a value > 0 the check
  // stage never accepts an outsupported candidate (ours, not the thesis':
  // docs/method.md): a second placement that explains more of the prior
  // map's transmitters is evidence against the first that visibility over a
  // few hexagons cannot outweigh. 0: off (the thesis' rule).
  double outsupported_distance_m = 0.0;
  // How a compared hexagon is marked. kHThreshold: eq. 3.14, |H_u - H_p| >=
  // h_threshold for some pair (the thesis). kBayesFactor: a statistical test
  // on the counters instead (an idea of issue 3, measured in
  // docs/evaluation.md): some pair's Bayes factor for "the maps see the
  // transmitter with different probabilities" against "with the same" is at
  // least bayes_factor (LogVisibilityBayesFactor,
  // core/visibility/visibility_metric.h). The test runs on the direct metric
  // (the prior map moved per candidate), not the fused evaluator: slower for
  // large maps.
  enum class MismatchTest { kHThreshold, kBayesFactor };
  MismatchTest mismatch_test = MismatchTest::kHThreshold;
  // kBayesFactor: the factor that marks a pair, > 1 (2: one visit seen
  // against one not seen; 6: two against two).
  double bayes_factor = 3.0;
  // A shift tolerance of the mismatch (MismatchRule::tolerance_rings,
  // core/visibility/visibility_metric.h; ours, not the thesis'): a pair marks
  // a hexagon only if it also disagrees with the other map's counters in
  // every hexagon within this many rings, so that a SLAM map placed a
  // hexagon off, or a visibility border inside a hexagon, does not mark the
  // right candidate. 0: eq. 3.14 as it stands; at most 3. Like kBayesFactor
  // it runs on the direct metric.
  int mismatch_tolerance_rings = 0;
  // How the prior map is moved onto the user map's grid to be compared.
  // false: its hexagon centres are moved and each hexagon's counters go to
  // the hexagon its centre lands in (3.3.2, the thesis), which moves part of
  // every visibility border by a hexagon even at the right transform. true
  // (ours, not the thesis': docs/method.md, "The area-weighted move"): each
  // compared hexagon gets the area-weighted mean of the prior hexagons that
  // cover at least half of it (AreaWeightedMove). Only the comparison
  // changes; the combination (eqs. 3.15, 3.16) still moves by centre. Like
  // kBayesFactor it runs on the direct metric.
  bool area_weighted_move = false;
  // Unclear associations (ours, not the thesis': docs/method.md, "Unclear
  // associations"): the check stage refuses a candidate under whose
  // transform some associated pair (u, p), d apart, has a transmitter of the
  // other map, of a compatible kind, closer than association_margin * d to u
  // or to p: the pair could as well be another. 0: off (the thesis); else
  // >= 1.
  double association_margin = 0.0;
  // ... or under whose transform an unassociated transmitter of each map, of
  // compatible kinds, lie closer than this to each other: the combination
  // would likely hold one transmitter twice. Metres; 0: off (the thesis).
  double duplicate_distance_m = 0.0;
  // Visibility inferred along rays (ours, not the thesis': docs/method.md,
  // "Visibility inferred along rays"; RayInference,
  // core/visibility/ray_inference.h): with a value > 0 the check stage also
  // compares, for each associated pair, a hexagon that one map observed with
  // what the other map's clear hexagons imply there along the rays from its
  // transmitter (seen: every hexagon between it and the transmitter; not
  // seen: every hexagon behind it), up to this far, metres. An inferred
  // counter is compared only with an observed one. Measured on the fused
  // evaluator's ray tables where nothing else asks the direct metric
  // (UsesRayTables, core/matching/check_stage.h). 0: off (the thesis).
  double ray_reach_m = 0.0;
  // ... and with ray_seen_only only "seen" is inferred (towards the
  // transmitter), not "not seen" behind a hexagon (RayInferenceOptions).
  bool ray_seen_only = false;
  // ... and with ray_not_seen_only only "not seen" behind a hexagon, the
  // half that holds in any building of single reflections (not with
  // ray_seen_only).
  bool ray_not_seen_only = false;
  // ... and with ray_once_per_visit every visit of a map is compared at most
  // once: at its own hexagon where the other map observed the pair's
  // transmitter, else at the nearest hexagon along its ray where it did
  // (WithInferredOncePerVisit); without it, every hexagon the ray reached
  // that the other map observed.
  bool ray_once_per_visit = false;
  // ... and a candidate whose maps share fewer hexagons than this that both
  // observed (VisibilityMismatch::n_observed: compared without a ratio
  // inferred along rays) cannot be judged either: the rays add evidence to
  // an overlap, they do not make one. Ours (docs/method.md, "Observed
  // overlap with rays"; docs/evaluation.md). 0: off. Without rays every
  // compared hexagon is observed, so it is min_common_cells' rule again.
  int min_observed_common_cells = 0;
  // Standard method: raw associations kept by the search (best cost first)
  // before extension and de-duplication; must be >= max_list_size.
  int candidate_pool_size = 2000;
  // Combination: particles of merged clouds within one square cell of this
  // side are merged into one (grid resampling, 2.2.3), metres.
  double particle_grid_m = 0.1;

  // The compared hexagons a candidate needs to be judged between maps of
  // user_cells and prior_cells hexagons: min_common_cells, raised by
  // min_common_fraction.
  int MinCommonCells(std::size_t user_cells, std::size_t prior_cells) const;

  // Ok, or a message naming the field, its value and the rule it breaks.
  Status Validate() const;
};

}  // namespace fleetmap

#endif  // FLEETMAP_CORE_MATCHING_MATCHING_OPTIONS_H_

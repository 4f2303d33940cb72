#ifndef FLEETMAP_CORE_MATCHING_CHECK_STAGE_H_
#define FLEETMAP_CORE_MATCHING_CHECK_STAGE_H_

#include <memory>
#include <optional>
#include <span>
#include <string_view>
#include <vector>

#include "core/map/hybrid_map.h"
#include "core/matching/match_candidate.h"
#include "core/matching/matching_options.h"
#include "core/visibility/mismatch_evaluator.h"
#include "core/visibility/ray_inference.h"
#include "core/visibility/visibility_metric.h"

namespace fleetmap {

enum class CheckOutcome {
  kAccepted,                // V_ratio <= V_threshold
  kAcceptedWithoutOverlap,  // first candidate, no overlap to judge (thesis 3.3)
  kRejectedMismatch,        // V_ratio > V_threshold
  kRejectedNoOverlap,       // later candidate, nothing to judge it by
  kNotChecked,              // check stage disabled: taken as the method gave it
  kPassedNotBest,           // passed, but another candidate agreed better (kBestVisibility)
  kRejectedOutsupported,    // another candidate elsewhere associates more (outsupported_distance_m)
  kNotChosen,               // passed, but another candidate scored higher (kSeparated)
  kRejectedNotSeparated,    // scored highest, but not clear of a candidate elsewhere (kSeparated)
  kRejectedUnclearAssociation,  // an association could be another, or a transmitter held twice
};

std::string_view CheckOutcomeName(CheckOutcome outcome);

struct CandidateCheck {
  std::size_t candidate_index = 0;  // into the method's list
  VisibilityMismatch mismatch;
  CheckOutcome outcome = CheckOutcome::kNotChecked;
};

// The two sides of the check stage's evaluator, made before: the user map's
// (VisibilityMismatchEvaluator::CompileUser(user.visibility)) and the prior
// map's (CompilePrior(prior.visibility)), or, where the options measure on
// the evaluator's ray tables (UsesRayTables), ray_user
// (CompileRayUserSide(user, options)) and ray_prior (CompileRayPriorSide);
// any may be null, and is then made where it is needed.
struct CheckStageTables {
  std::shared_ptr<const VisibilityMismatchEvaluator::UserTable> user;
  std::shared_ptr<const VisibilityMismatchEvaluator::PriorTable> prior;
  std::shared_ptr<const VisibilityMismatchEvaluator::RayUserSide> ray_user;
  std::shared_ptr<const VisibilityMismatchEvaluator::RayPriorSide> ray_prior;
};

// What RayInference of a map is asked for under options (ray_reach_m and
// the halves; eq. 3.14's h_threshold; reliable_max_std_m).
RayInferenceOptions RayOptions(const MatchingOptions& options);
// Whether MismatchMeter measures under options on the fused evaluator with
// visibility inferred along rays: ray_reach_m > 0 without anything only the
// direct metric knows (mismatch_test kBayesFactor,
// mismatch_tolerance_rings, area_weighted_move, ray_once_per_visit).
bool UsesRayTables(const MatchingOptions& options);
// A map's side of the ray tables, as user or as prior: RayInference of the
// map under options, compiled with the map (CompileRayUser, CompileRayPrior).
std::shared_ptr<const VisibilityMismatchEvaluator::RayUserSide> CompileRayUserSide(
    const HybridMap& user, const MatchingOptions& options);
std::shared_ptr<const VisibilityMismatchEvaluator::RayPriorSide> CompileRayPriorSide(
    const HybridMap& prior, const MatchingOptions& options);

// The visibility mismatch (3.2) of candidate transforms of one pair of maps,
// by the rule the options name: eq. 3.14 on the fused evaluator
// (VisibilityMismatchEvaluator), also with visibility inferred along rays
// (ray_reach_m: RayInference of both maps, made once, in the evaluator's
// ray tables: UsesRayTables), or, with the statistical
// test (mismatch_test), a shift tolerance (mismatch_tolerance_rings), the
// area-weighted move (area_weighted_move) or every ray's visit compared once
// (ray_once_per_visit), the direct metric (ComputeVisibilityMismatch by a
// MismatchRule, on the prior map moved per candidate).
// Every caller that judges candidates (the check stage, the first candidate
// with the check stage off, the evaluation's evidence) measures with it, so
// that all use the same rule. Holds references to both maps.
class MismatchMeter {
 public:
  MismatchMeter(const HybridMap& user, const HybridMap& prior, const MatchingOptions& options,
                CheckStageTables tables = {});
  VisibilityMismatch Evaluate(const Rigid2d& user_from_prior,
                              std::span<const Association> associations);

 private:
  const VisibilityMap& user_;
  const VisibilityMap& prior_;
  MismatchRule rule_;
  bool area_weighted_ = false;                            // options.area_weighted_move
  bool base_rate_ = false;                                // options.informative_by_base_rate
  std::optional<VisibilityMap> user_inferred_, prior_inferred_;  // options.ray_reach_m > 0
  std::vector<RayVisit> user_visits_, prior_visits_;             // options.ray_once_per_visit
  bool once_per_visit_ = false;
  absl::flat_hash_map<TransmitterId, double> user_shares_, prior_shares_;  // direct metric only
  std::optional<VisibilityMismatchEvaluator> evaluator_;  // eq. 3.14 without tolerance only
};

struct CheckStageResult {
  std::vector<CandidateCheck> checks;   // in the order tried
  std::optional<std::size_t> accepted;  // index into checks
};

// The check stage of thesis 3.3.2: walks the ordered list (at most
// max_list_size entries), moves the prior map by each candidate (transmitters
// and hexagon map, on the fixed grid) and compares its visibility with the
// user map over the candidate's associations (V_ratio, eq. 3.11); the first
// candidate with V_ratio <= v_threshold is accepted, or, with
// Selection::kBestVisibility, the passing one with the lowest V_ratio. See
// MatchingOptions::accept_first_without_overlap for maps that do not overlap.
// With Selection::kSeparated every listed candidate is checked and the one
// with the highest separation score is accepted if it passes and is clear of
// every candidate elsewhere (MatchingOptions::selection).
// tables: the sides of the evaluator made before, or null (made here).
// Per candidate: whether another one of the list associates more
// transmitters and places prior_transmitters more than distance_m elsewhere
// (MatchingOptions::outsupported_distance_m); all false for distance_m <= 0.
std::vector<bool> Outsupported(std::span<const MatchCandidate> candidates,
                               std::span<const Transmitter> prior_transmitters, double distance_m);

// Whether the candidate's associations are unclear
// (MatchingOptions::association_margin, duplicate_distance_m): with margin >
// 0, some associated pair (u, p), d apart under the candidate's transform,
// has a transmitter of the other map, of a compatible kind, closer than
// margin * d to u or to (moved) p; with duplicate_distance_m > 0, some
// unassociated user transmitter and unassociated prior transmitter of
// compatible kinds lie closer than that to each other.
bool UnclearAssociation(const MatchCandidate& candidate,
                        std::span<const Transmitter> user_transmitters,
                        std::span<const Transmitter> prior_transmitters, double margin,
                        double duplicate_distance_m);

CheckStageResult RunCheckStage(const HybridMap& user, const HybridMap& prior,
                               std::span<const MatchCandidate> candidates,
                               const MatchingOptions& options, CheckStageTables tables = {});

}  // namespace fleetmap

#endif  // FLEETMAP_CORE_MATCHING_CHECK_STAGE_H_

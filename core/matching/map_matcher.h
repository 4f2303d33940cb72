#ifndef FLEETMAP_CORE_MATCHING_MAP_MATCHER_H_
#define FLEETMAP_CORE_MATCHING_MAP_MATCHER_H_

#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "core/common/result.h"
#include "core/map/hybrid_map.h"
#include "core/matching/check_stage.h"
#include "core/matching/match_candidate.h"
#include "core/matching/matching_options.h"

namespace fleetmap {

enum class MatchVerdict {
  kMerged,                         // a candidate was accepted
  kRejected,                       // no candidate passed the check stage
  kNotEnoughReliableTransmitters,  // the method could not produce a candidate
};

std::string_view MatchVerdictName(MatchVerdict verdict);

// Everything a match decided and why.
struct MatchResult {
  MatchVerdict verdict = MatchVerdict::kNotEnoughReliableTransmitters;
  std::string reason;  // one sentence for people
  MatchingMethod method = MatchingMethod::kStandard;
  bool check_stage = true;
  int num_reliable_user = 0;
  int num_reliable_prior = 0;
  // The method's ordered list (at most max_list_size entries).
  std::vector<MatchCandidate> candidates;
  // The candidates tried by the check stage, in order; with the check stage
  // off, only the first, marked kNotChecked, with its mismatch for reference.
  std::vector<CandidateCheck> tried;
  // When merged: the accepted candidate's transform, associations, mismatch.
  std::optional<std::size_t> accepted_candidate;  // index into candidates
  Rigid2d user_from_prior;
  std::vector<Association> associations;
  VisibilityMismatch mismatch;
};

// Matches the prior map onto the user map (thesis 3.3): the configured
// classical method produces its ordered list, then the check stage (3.3.2),
// if enabled, picks the first candidate whose visibility agrees. Fails only
// for invalid options or maps of different hex sizes.
// tables: as RunCheckStage's.
Result<MatchResult> MatchMaps(const HybridMap& user, const HybridMap& prior,
                              const MatchingOptions& options, CheckStageTables tables = {});

// Re-checks an earlier match on newer revisions of the maps, at the cost of
// a check-stage evaluation per candidate instead of a search (the merger's
// fast path, docs/merger.md). The earlier associations whose transmitters
// are still in both maps seed one candidate, completed as the methods
// complete theirs (CompleteCandidate: fit, extension step 3.3.1.1.4,
// refit); so does each of the earlier match's rivals (RivalAssociations).
// The check stage then judges the accepted candidate first and the rivals
// after it, as a list of its own, so the verdict, transform and mismatch
// mean what MatchMaps' do: a rival that now out-associates the candidate
// (outsupported_distance_m), comes within separation_margin of its score
// (the separated selection) or is chosen instead of it makes the verdict
// kRejected. kNotEnoughReliableTransmitters when fewer than the method's
// minimum of reliable pairs (nt, or 2 for the rotation method) remain of the
// accepted candidate's or they no longer fit within association_distance_m
// (a rival that no longer fits is dropped). It neither looks for new
// candidates nor tests ambiguity (reject_ambiguous): a full MatchMaps does.
// tables: as RunCheckStage's (the merger keeps the reference map's user
// table, and its decoding thread makes each agent map's prior table).
Result<MatchResult> VerifyMatch(const HybridMap& user, const HybridMap& prior,
                                std::span<const Association> earlier,
                                const MatchingOptions& options, CheckStageTables tables = {},
                                std::span<const std::vector<Association>> rivals = {});

// The rivals of a merged match, for VerifyMatch: the associations of every
// candidate the check stage judged, other than the accepted one, that
// associates at least as many transmitters and places some of
// prior_transmitters more than distance_m from where the accepted one does
// (the candidates the outsupported rule and the separated selection's lead
// compare it with). Empty unless the match merged.
std::vector<std::vector<Association>> RivalAssociations(
    const MatchResult& match, std::span<const Transmitter> prior_transmitters, double distance_m);

}  // namespace fleetmap

#endif  // FLEETMAP_CORE_MATCHING_MAP_MATCHER_H_

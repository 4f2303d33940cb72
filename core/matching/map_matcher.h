#ifndef FLEETMAP_CORE_MATCHING_MAP_MATCHER_H_
#define FLEETMAP_CORE_MATCHING_MAP_MATCHER_H_

#include <optional>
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
Result<MatchResult> MatchMaps(const HybridMap& user, const HybridMap& prior,
                              const MatchingOptions& options);

}  // namespace fleetmap

#endif  // FLEETMAP_CORE_MATCHING_MAP_MATCHER_H_

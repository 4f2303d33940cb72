#include "core/matching/map_matcher.h"

#include <sstream>

#include "core/matching/rotation_matcher.h"
#include "core/matching/standard_matcher.h"
#include "core/visibility/mismatch_evaluator.h"

namespace fleetmap {

std::string_view MatchVerdictName(MatchVerdict verdict) {
  switch (verdict) {
    case MatchVerdict::kMerged:
      return "merged";
    case MatchVerdict::kRejected:
      return "rejected";
    case MatchVerdict::kNotEnoughReliableTransmitters:
      return "not_enough_reliable_transmitters";
  }
  return "unknown";
}

Result<MatchResult> MatchMaps(const HybridMap& user, const HybridMap& prior,
                              const MatchingOptions& options) {
  if (Status valid = options.Validate(); !valid) return Error(valid.error());
  if (user.visibility.hex_side_m() != prior.visibility.hex_side_m()) {
    std::ostringstream out;
    out << "hex side lengths differ: user map " << user.visibility.hex_side_m() << " m, prior map "
        << prior.visibility.hex_side_m() << " m";
    return Error(out.str());
  }

  MatchResult result;
  result.method = options.method;
  result.check_stage = options.check_stage;
  for (const Transmitter& t : user.transmitters) {
    result.num_reliable_user += IsReliable(t, options.reliable_max_std_m);
  }
  for (const Transmitter& t : prior.transmitters) {
    result.num_reliable_prior += IsReliable(t, options.reliable_max_std_m);
  }
  result.candidates = options.method == MatchingMethod::kStandard
                          ? StandardMethodCandidates(user, prior, options)
                          : RotationMethodCandidates(user, prior, options);

  std::ostringstream reason;
  if (result.candidates.empty()) {
    const int needed = options.method == MatchingMethod::kStandard ? options.nt : 2;
    reason << "the " << MatchingMethodName(options.method) << " method needs " << needed
           << " reliable transmitters per map (std <= " << options.reliable_max_std_m
           << " m); the user map has " << result.num_reliable_user << ", the prior map "
           << result.num_reliable_prior;
    result.verdict = MatchVerdict::kNotEnoughReliableTransmitters;
    result.reason = reason.str();
    return result;
  }

  if (options.check_stage) {
    CheckStageResult check = RunCheckStage(user, prior, result.candidates, options);
    result.tried = std::move(check.checks);
    if (check.accepted) {
      const CandidateCheck& accepted = result.tried[*check.accepted];
      result.accepted_candidate = accepted.candidate_index;
      result.mismatch = accepted.mismatch;
      if (accepted.outcome == CheckOutcome::kAcceptedWithoutOverlap) {
        reason << "candidate 1 accepted without a visibility check: the maps share fewer than "
               << options.min_common_cells << " comparable hexagons ("
               << options.min_informative_cells << " informative) under it";
      } else {
        reason << "candidate " << accepted.candidate_index + 1 << " of " << result.candidates.size()
               << " passed the check stage (V_ratio " << *accepted.mismatch.v_ratio()
               << " <= " << options.v_threshold << " over " << accepted.mismatch.n_common
               << " common hexagons)";
      }
    } else {
      reason << "none of the " << result.tried.size()
             << " candidates tried passed the check stage (V_threshold " << options.v_threshold
             << ")";
    }
  } else {
    VisibilityMismatchEvaluator evaluator(user.visibility, prior.visibility, options.h_threshold);
    CandidateCheck first;
    first.mismatch =
        evaluator.Evaluate(result.candidates[0].user_from_prior, result.candidates[0].associations);
    result.tried.push_back(first);
    result.accepted_candidate = 0;
    result.mismatch = first.mismatch;
    reason << "first candidate of the " << MatchingMethodName(options.method)
           << " method taken (check stage off)";
  }

  if (result.accepted_candidate) {
    const MatchCandidate& c = result.candidates[*result.accepted_candidate];
    result.verdict = MatchVerdict::kMerged;
    result.user_from_prior = c.user_from_prior;
    result.associations = c.associations;
  } else {
    result.verdict = MatchVerdict::kRejected;
  }
  result.reason = reason.str();
  return result;
}

}  // namespace fleetmap

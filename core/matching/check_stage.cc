#include "core/matching/check_stage.h"

#include <algorithm>

#include "core/visibility/mismatch_evaluator.h"

namespace fleetmap {

std::string_view CheckOutcomeName(CheckOutcome outcome) {
  switch (outcome) {
    case CheckOutcome::kAccepted:
      return "accepted";
    case CheckOutcome::kAcceptedWithoutOverlap:
      return "accepted_without_overlap";
    case CheckOutcome::kRejectedMismatch:
      return "rejected_mismatch";
    case CheckOutcome::kRejectedNoOverlap:
      return "rejected_no_overlap";
    case CheckOutcome::kNotChecked:
      return "not_checked";
  }
  return "unknown";
}

CheckStageResult RunCheckStage(const HybridMap& user, const HybridMap& prior,
                               std::span<const MatchCandidate> candidates,
                               const MatchingOptions& options) {
  CheckStageResult result;
  if (candidates.empty()) return result;
  VisibilityMismatchEvaluator evaluator(user.visibility, prior.visibility, options.h_threshold);
  const std::size_t n = std::min<std::size_t>(candidates.size(), options.max_list_size);
  for (std::size_t i = 0; i < n; ++i) {
    CandidateCheck check;
    check.candidate_index = i;
    check.mismatch = evaluator.Evaluate(candidates[i].user_from_prior, candidates[i].associations);
    if (check.mismatch.n_common < options.min_common_cells) {
      check.outcome = (i == 0 && options.accept_first_without_overlap)
                          ? CheckOutcome::kAcceptedWithoutOverlap
                          : CheckOutcome::kRejectedNoOverlap;
    } else {
      check.outcome = *check.mismatch.v_ratio() <= options.v_threshold
                          ? CheckOutcome::kAccepted
                          : CheckOutcome::kRejectedMismatch;
    }
    result.checks.push_back(check);
    if (check.outcome == CheckOutcome::kAccepted ||
        check.outcome == CheckOutcome::kAcceptedWithoutOverlap) {
      result.accepted = result.checks.size() - 1;
      break;
    }
  }
  return result;
}

}  // namespace fleetmap

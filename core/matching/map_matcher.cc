#include "core/matching/map_matcher.h"

#include <algorithm>
#include <optional>
#include <sstream>
#include <utility>

#include "core/matching/check_stage.h"
#include "core/matching/point_association.h"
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

namespace {

// What MatchMaps and VerifyMatch share: the options, the hex sizes and the
// reliable counts, before any candidate is made.
Result<MatchResult> Prepare(const HybridMap& user, const HybridMap& prior,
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
  return result;
}

// Judges result.candidates (non-empty) with the check stage, or takes the
// first with the check stage off, and fills the verdict.
void Decide(const HybridMap& user, const HybridMap& prior, const MatchingOptions& options,
            MatchResult& result, CheckStageTables tables) {
  std::ostringstream reason;
  if (options.check_stage) {
    CheckStageResult check =
        RunCheckStage(user, prior, result.candidates, options, std::move(tables));
    result.tried = std::move(check.checks);
    if (check.accepted) {
      const CandidateCheck& accepted = result.tried[*check.accepted];
      result.accepted_candidate = accepted.candidate_index;
      result.mismatch = accepted.mismatch;
      if (accepted.outcome == CheckOutcome::kAcceptedWithoutOverlap) {
        reason << "candidate 1 accepted without a visibility check: the maps share fewer than "
               << options.MinCommonCells(user.visibility.num_cells(), prior.visibility.num_cells())
               << " comparable hexagons (" << options.min_informative_cells
               << " informative) under it";
      } else {
        reason << "candidate " << accepted.candidate_index + 1 << " of " << result.candidates.size()
               << " passed the check stage (V_ratio " << *accepted.mismatch.v_ratio()
               << " <= " << options.v_threshold << " over " << accepted.mismatch.n_common
               << " common hexagons)";
        if (options.selection == MatchingOptions::Selection::kSeparated) {
          reason << ", scored highest (" << accepted.mismatch.n_informative << " informative, "
                 << accepted.mismatch.n_marked << " marked) and leads every candidate elsewhere by "
                 << options.separation_margin << " or more";
        }
      }
    } else if (const auto top = std::ranges::find(result.tried, CheckOutcome::kRejectedNotSeparated,
                                                  &CandidateCheck::outcome);
               top != result.tried.end()) {
      reason << "candidate " << top->candidate_index + 1 << " of " << result.candidates.size()
             << " scored highest (" << top->mismatch.n_informative << " informative, "
             << top->mismatch.n_marked << " marked hexagons) but is not separated (least score "
             << options.separation_min_score << ", a lead of " << options.separation_margin
             << " over every candidate more than " << options.separation_distance_m
             << " m elsewhere)";
    } else {
      reason << "none of the " << result.tried.size()
             << " candidates tried passed the check stage (V_threshold " << options.v_threshold
             << ")";
    }
  } else {
    MismatchMeter meter(user, prior, options, std::move(tables));
    CandidateCheck first;
    first.mismatch =
        meter.Evaluate(result.candidates[0].user_from_prior, result.candidates[0].associations);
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
}

int MinimumReliablePairs(const MatchingOptions& options) {
  return options.method == MatchingMethod::kStandard ? options.nt : 2;
}

}  // namespace

Result<MatchResult> MatchMaps(const HybridMap& user, const HybridMap& prior,
                              const MatchingOptions& options, CheckStageTables tables) {
  Result<MatchResult> prepared = Prepare(user, prior, options);
  if (!prepared) return prepared;
  MatchResult& result = *prepared;
  result.candidates = options.method == MatchingMethod::kStandard
                          ? StandardMethodCandidates(user, prior, options)
                          : RotationMethodCandidates(user, prior, options);
  if (result.candidates.empty()) {
    std::ostringstream reason;
    reason << "the " << MatchingMethodName(options.method) << " method needs "
           << MinimumReliablePairs(options)
           << " reliable transmitters per map (std <= " << options.reliable_max_std_m
           << " m); the user map has " << result.num_reliable_user << ", the prior map "
           << result.num_reliable_prior;
    result.verdict = MatchVerdict::kNotEnoughReliableTransmitters;
    result.reason = reason.str();
    return result;
  }
  Decide(user, prior, options, result, std::move(tables));
  return result;
}

Result<MatchResult> VerifyMatch(const HybridMap& user, const HybridMap& prior,
                                std::span<const Association> earlier,
                                const MatchingOptions& options, CheckStageTables tables,
                                std::span<const std::vector<Association>> rivals) {
  Result<MatchResult> prepared = Prepare(user, prior, options);
  if (!prepared) return prepared;
  MatchResult& result = *prepared;
  const std::vector<MatchPoint> user_points = MatchPointsOf(user, options.reliable_max_std_m);
  const std::vector<MatchPoint> prior_points = MatchPointsOf(prior, options.reliable_max_std_m);
  const auto find = [](const std::vector<MatchPoint>& points, TransmitterId id) {
    return std::find_if(points.begin(), points.end(),
                        [id](const MatchPoint& p) { return p.id == id; });
  };
  // The associations whose transmitters both maps still hold, and how many
  // of them pair reliable transmitters.
  const auto still_held = [&](std::span<const Association> associations) {
    std::pair<std::vector<Association>, int> out;
    for (const Association& a : associations) {
      const auto u = find(user_points, a.user_id);
      const auto p = find(prior_points, a.prior_id);
      if (u == user_points.end() || p == prior_points.end()) continue;
      out.first.push_back(a);
      out.second += u->reliable && p->reliable;
    }
    return out;
  };
  const auto complete = [&](const std::pair<std::vector<Association>, int>& seed) {
    std::optional<MatchCandidate> candidate;
    if (seed.second >= MinimumReliablePairs(options)) {
      candidate = CompleteCandidate(user_points, prior_points, seed.first, 0.0,
                                    options.association_distance_m);
    }
    return candidate;
  };
  const auto seed = still_held(earlier);
  const int reliable_pairs = seed.second;
  std::optional<MatchCandidate> candidate = complete(seed);
  if (!candidate) {
    std::ostringstream reason;
    reason << reliable_pairs << " of the " << earlier.size()
           << " earlier associations remain between reliable transmitters"
           << (reliable_pairs >= MinimumReliablePairs(options)
                   ? ", but they no longer fit within the association distance"
                   : " (the method needs " + std::to_string(MinimumReliablePairs(options)) + ")");
    result.verdict = MatchVerdict::kNotEnoughReliableTransmitters;
    result.reason = reason.str();
    return result;
  }
  result.candidates.push_back(std::move(*candidate));
  for (const std::vector<Association>& rival : rivals) {
    if (std::optional<MatchCandidate> c = complete(still_held(rival))) {
      result.candidates.push_back(std::move(*c));
    }
  }
  Decide(user, prior, options, result, std::move(tables));
  if (result.verdict == MatchVerdict::kMerged && *result.accepted_candidate != 0) {
    // A rival took the earlier match's place: that is for a full match to
    // decide.
    result.verdict = MatchVerdict::kRejected;
    result.reason = "a rival of the earlier match now wins the check stage (" + result.reason + ")";
    result.accepted_candidate.reset();
    result.associations.clear();
    result.user_from_prior = Rigid2d::Identity();
    result.mismatch = {};
    return result;
  }
  result.reason = "re-verified the earlier associations: " + result.reason;
  return result;
}

std::vector<std::vector<Association>> RivalAssociations(
    const MatchResult& match, std::span<const Transmitter> prior_transmitters, double distance_m) {
  std::vector<std::vector<Association>> out;
  if (match.verdict != MatchVerdict::kMerged || !match.accepted_candidate) return out;
  const MatchCandidate& accepted = match.candidates[*match.accepted_candidate];
  for (const CandidateCheck& check : match.tried) {
    if (check.candidate_index == *match.accepted_candidate) continue;
    const MatchCandidate& other = match.candidates[check.candidate_index];
    if (other.associations.size() < accepted.associations.size() ||
        FarthestDisplacement(accepted.user_from_prior, other.user_from_prior, prior_transmitters) <=
            distance_m) {
      continue;
    }
    out.push_back(other.associations);
  }
  return out;
}

}  // namespace fleetmap

#include "core/evaluation/match_evaluation.h"

#include <algorithm>

#include <fmt/format.h>

#include "core/common/result.h"
#include "core/matching/map_combiner.h"

namespace fleetmap {
namespace {

// Distance of a map's estimate of transmitter id from the truth, in the
// world; infinite for a transmitter the truth does not know.
double ErrorOf(const HybridMap& map, const Rigid2d& world_from_map, TransmitterId id,
               const EvaluationTruth& truth) {
  const Transmitter* t = map.FindTransmitter(id);
  const auto it = truth.world_position.find(id);
  if (t == nullptr || it == truth.world_position.end()) return INFINITY;
  return (world_from_map * t->position - it->second).norm();
}

}  // namespace

MatchEvaluation EvaluateMerge(const HybridMap& user, const Rigid2d& world_from_user,
                              const HybridMap& prior, const Rigid2d& world_from_prior,
                              const Rigid2d& user_from_prior,
                              std::span<const Association> associations,
                              const EvaluationTruth& truth, double particle_grid_m) {
  MatchEvaluation e;
  e.merged = true;
  const auto user_error = [&](TransmitterId id) {
    return ErrorOf(user, world_from_user, id, truth);
  };
  const auto prior_error = [&](TransmitterId id) {
    return ErrorOf(prior, world_from_prior, id, truth);
  };
  bool failed = false;

  // Wrong associations.
  for (const Association& a : associations) {
    if (a.user_id != a.prior_id) {
      failed = true;
      e.reasons.push_back(
          fmt::format("wrong association: user {} <- prior {}", a.user_id, a.prior_id));
    }
  }
  // Missed associations: a duplicate in the combined map.
  for (const Transmitter& p : prior.transmitters) {
    if (user.FindTransmitter(p.id) == nullptr) continue;
    const bool associated = std::any_of(associations.begin(), associations.end(),
                                        [&](const Association& a) { return a.prior_id == p.id; });
    if (associated) continue;
    if (user_error(p.id) > truth.error_m || prior_error(p.id) > truth.error_m) {
      e.reasons.push_back(
          fmt::format("transmitter {} duplicated, exempt: an input estimate is off "
                      "by more than {} m",
                      p.id, truth.error_m));
      continue;
    }
    failed = true;
    e.reasons.push_back(fmt::format("transmitter {} not associated: duplicated", p.id));
  }
  // Combined positions against the truth.
  const HybridMap combined =
      CombineMaps(user, prior, user_from_prior, associations, particle_grid_m);
  absl::flat_hash_map<TransmitterId, TransmitterId> prior_of_combined;
  for (const auto& [prior_id, combined_id] : CombinedIdsFromPrior(user, prior, associations)) {
    prior_of_combined[combined_id] = prior_id;
  }
  for (const Transmitter& c : combined.transmitters) {
    const bool from_user = user.FindTransmitter(c.id) != nullptr;
    const auto from_prior = prior_of_combined.find(c.id);
    // Identity: the user's id, else the prior transmitter's (scene) id.
    const TransmitterId identity = from_user ? c.id : from_prior->second;
    const auto it = truth.world_position.find(identity);
    if (it == truth.world_position.end()) continue;  // spurious in the input: not matching's fault
    const double error = (world_from_user * c.position - it->second).norm();
    if (error <= truth.error_m) continue;
    const bool input_error =
        (from_user && user_error(c.id) > truth.error_m) ||
        (from_prior != prior_of_combined.end() && prior_error(from_prior->second) > truth.error_m);
    if (input_error) {
      e.reasons.push_back(
          fmt::format("combined transmitter {} is {:.2f} m off, exempt: an input "
                      "estimate was already off",
                      identity, error));
      continue;
    }
    failed = true;
    e.reasons.push_back(
        fmt::format("combined transmitter {} is {:.2f} m from the truth", identity, error));
  }
  e.outcome = failed ? MatchOutcome::kFailure : MatchOutcome::kSuccess;
  e.wrong_merge = failed;
  return e;
}

MatchEvaluation EvaluateMatch(const HybridMap& user, const Rigid2d& world_from_user,
                              const HybridMap& prior, const Rigid2d& world_from_prior,
                              const MatchResult& result, const MatchEvaluation* without_check,
                              const EvaluationTruth& truth, double particle_grid_m) {
  switch (result.verdict) {
    case MatchVerdict::kNotEnoughReliableTransmitters:
      return MatchEvaluation{MatchOutcome::kExcluded,
                             false,
                             false,
                             {"the method found no candidate: " + result.reason}};
    case MatchVerdict::kMerged:
      return EvaluateMerge(user, world_from_user, prior, world_from_prior, result.user_from_prior,
                           result.associations, truth, particle_grid_m);
    case MatchVerdict::kRejected:
      break;
  }
  FLEETMAP_CHECK(without_check != nullptr, "a rejection is judged against the plain method");
  MatchEvaluation e;
  if (without_check->outcome == MatchOutcome::kExcluded) return *without_check;
  e.outcome = without_check->outcome == MatchOutcome::kSuccess ? MatchOutcome::kFailure
                                                               : MatchOutcome::kSuccess;
  e.reasons.push_back(e.outcome == MatchOutcome::kSuccess
                          ? "check stage rejected every candidate and avoided a wrong merge"
                          : "check stage rejected every candidate and lost a right merge");
  return e;
}

std::vector<TransmitterError> TransmitterErrors(const HybridMap& map, const Rigid2d& world_from_map,
                                                const EvaluationTruth& truth) {
  std::vector<TransmitterError> errors;
  for (const Transmitter& t : map.transmitters) {
    const auto it = truth.world_position.find(t.id);
    if (it == truth.world_position.end()) continue;
    errors.push_back({t.id, (world_from_map * t.position - it->second).norm(), PositionStdDev(t)});
  }
  return errors;
}

}  // namespace fleetmap

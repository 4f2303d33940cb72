#ifndef FLEETMAP_CORE_EVALUATION_MATCH_EVALUATION_H_
#define FLEETMAP_CORE_EVALUATION_MATCH_EVALUATION_H_

#include <span>
#include <string>
#include <vector>

#include <absl/container/flat_hash_map.h>

#include "core/map/hybrid_map.h"
#include "core/matching/map_matcher.h"

namespace fleetmap {

// What the evaluation knows and matching never sees: where a map's frame
// lies in the world. Transmitter ids of evaluated maps are the scene
// transmitter ids (the simulator's component track ids), so a transmitter's
// true position is looked up by its id.
struct EvaluationTruth {
  absl::flat_hash_map<TransmitterId, Eigen::Vector2d> world_position;  // by scene id
  double error_m = 2.0;  // thesis 4.2: a transmitter is wrong beyond 2 m
};

enum class MatchOutcome {
  kSuccess,
  kFailure,
  kExcluded,  // the classical method could not match: not counted (4.2)
};

struct MatchEvaluation {
  MatchOutcome outcome = MatchOutcome::kExcluded;
  bool merged = false;               // a combined map was produced
  bool wrong_merge = false;          // merged and unsuccessful: the case to avoid
  std::vector<std::string> reasons;  // why it failed, or what was exempted
};

// The success criterion of thesis 4.2 for one combination of user and prior
// map (both with their world_from_map transforms):
//  - a wrong association (user and prior transmitter are not the same one)
//    fails;
//  - a transmitter in both maps left unassociated (a duplicate in the
//    combined map) fails, unless one map's estimate of it is already more
//    than error_m from the truth (an input error, not a matching error);
//  - a combined transmitter more than error_m from the truth fails, unless
//    an estimate it came from was already that far off.
MatchEvaluation EvaluateMerge(const HybridMap& user, const Rigid2d& world_from_user,
                              const HybridMap& prior, const Rigid2d& world_from_prior,
                              const Rigid2d& user_from_prior,
                              std::span<const Association> associations,
                              const EvaluationTruth& truth, double particle_grid_m);

// The verdict of one match result: excluded when the method found no
// candidate, otherwise EvaluateMerge of the merged candidate. A result whose
// check stage rejected every candidate takes the opposite of `without_check`,
// the verdict of the same method without the check stage (4.2: avoiding a
// wrong merge is a success, losing a right one a failure).
MatchEvaluation EvaluateMatch(const HybridMap& user, const Rigid2d& world_from_user,
                              const HybridMap& prior, const Rigid2d& world_from_prior,
                              const MatchResult& result, const MatchEvaluation* without_check,
                              const EvaluationTruth& truth, double particle_grid_m);

// How far one of a map's transmitters lies from the truth (evaluation only).
struct TransmitterError {
  TransmitterId id = 0;
  double error_m = 0.0;  // |world_from_map * position - true position|
  double std_m = 0.0;    // PositionStdDev: reliable for matching below max_std_m (3.3.1)
};

// Every transmitter of `map` that the truth knows, in the map's order.
std::vector<TransmitterError> TransmitterErrors(const HybridMap& map, const Rigid2d& world_from_map,
                                                const EvaluationTruth& truth);

}  // namespace fleetmap

#endif  // FLEETMAP_CORE_EVALUATION_MATCH_EVALUATION_H_

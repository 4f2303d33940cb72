#ifndef FLEETMAP_CORE_MATCHING_STANDARD_MATCHER_H_
#define FLEETMAP_CORE_MATCHING_STANDARD_MATCHER_H_

#include <span>
#include <vector>

#include "core/map/hybrid_map.h"
#include "core/matching/match_candidate.h"
#include "core/matching/matching_options.h"
#include "core/matching/point_association.h"

namespace fleetmap {

// The standard method of thesis 3.3.1.1 ([7]): over all associations of NT
// reliable user transmitters with NT reliable prior transmitters, the cost is
// the sum over transmitter pairs of the squared difference of their distances
// in the two maps (step 2). The search is exhaustive with branch and bound
// (a partial association is dropped once its cost reaches the worst of the
// candidate_pool_size best found so far), so the best candidates are exactly
// those of the full enumeration. Each is fitted (step 3), extended (step 4),
// and the list is returned best first (cost, then residual), without
// duplicate association sets, at most max_list_size long.
//
// Empty when either map has fewer than NT reliable transmitters. Associations
// whose NT user transmitters all lie within association_distance_m of each
// other are skipped: they cannot fix the rotation.
// One raw association of the search: NT user and NT prior indices into the
// given point lists, and its cost (step 2 criterion, m^2).
struct StandardAssociation {
  double cost = 0.0;
  std::vector<int> user;
  std::vector<int> prior;

  friend auto operator<=>(const StandardAssociation&, const StandardAssociation&) = default;
};

// Step 2 alone: the pool_size associations of lowest cost between NT of the
// user and NT of the prior points, best first (ties by indices). Exhaustive
// with branch and bound. Associations whose user points all lie within
// min_span_m of each other are skipped.
std::vector<StandardAssociation> SearchStandardAssociations(std::span<const MatchPoint> user,
                                                            std::span<const MatchPoint> prior,
                                                            int nt, int pool_size,
                                                            double min_span_m);

std::vector<MatchCandidate> StandardMethodCandidates(const HybridMap& user, const HybridMap& prior,
                                                     const MatchingOptions& options);

}  // namespace fleetmap

#endif  // FLEETMAP_CORE_MATCHING_STANDARD_MATCHER_H_

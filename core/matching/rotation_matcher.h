#ifndef FLEETMAP_CORE_MATCHING_ROTATION_MATCHER_H_
#define FLEETMAP_CORE_MATCHING_ROTATION_MATCHER_H_

#include <vector>

#include "core/map/hybrid_map.h"
#include "core/matching/match_candidate.h"
#include "core/matching/matching_options.h"

namespace fleetmap {

// The rotation method of thesis 3.3.1.2: for every anchor association of a
// reliable user and a reliable prior transmitter (step 1), the translation
// brings the prior anchor onto the user anchor and the prior map is rotated
// about it through 360 degrees in rotation_step_deg steps (step 2); at every
// step the reliable transmitters within association_distance_m are
// associated. All anchors are tried (step 3; no early stop, the check stage
// wants the whole list). Each distinct association set with at least two
// associations (one cannot fix the rotation) is refitted by least squares
// and extended, and the list is ordered by the number of associations found
// by the sweep, ties broken by residual; duplicates are dropped and at most
// max_list_size kept.
std::vector<MatchCandidate> RotationMethodCandidates(const HybridMap& user, const HybridMap& prior,
                                                     const MatchingOptions& options);

}  // namespace fleetmap

#endif  // FLEETMAP_CORE_MATCHING_ROTATION_MATCHER_H_

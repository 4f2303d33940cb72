#ifndef FLEETMAP_CORE_MATCHING_MATCH_CANDIDATE_H_
#define FLEETMAP_CORE_MATCHING_MATCH_CANDIDATE_H_

#include <algorithm>
#include <span>
#include <vector>

#include "core/common/association.h"
#include "core/map/transmitter.h"
#include "core/transform/rigid2d.h"

namespace fleetmap {

// One entry of a classical method's ordered list (3.3.2 step 1).
struct MatchCandidate {
  Rigid2d user_from_prior;
  // All associations, sorted by user id: those that produced the candidate
  // and those added by the extension step (3.3.1.1 step 4).
  std::vector<Association> associations;
  // The method's own criterion. Standard method: sum of squared differences
  // of inter-transmitter distances of the NT associations, m^2 (lower is
  // better). Rotation method: number of associations found by the sweep
  // (higher is better).
  double criterion = 0.0;
  // RMS distance between associated reliable means after the fit, metres.
  double residual_rms_m = 0.0;
};

// How far apart two transforms put a map's transmitters: the largest
// |a * p - b * p| over their mean positions p, metres (0 for no
// transmitter). Two candidates farther apart than a few metres place the
// prior map in different places.
inline double FarthestDisplacement(const Rigid2d& a, const Rigid2d& b,
                                   std::span<const Transmitter> transmitters) {
  double farthest = 0.0;
  for (const Transmitter& t : transmitters) {
    farthest = std::max(farthest, (a * t.position - b * t.position).norm());
  }
  return farthest;
}

}  // namespace fleetmap

#endif  // FLEETMAP_CORE_MATCHING_MATCH_CANDIDATE_H_

#ifndef FLEETMAP_CORE_VISIBILITY_RAY_INFERENCE_H_
#define FLEETMAP_CORE_VISIBILITY_RAY_INFERENCE_H_

#include <span>
#include <vector>

#include "core/common/association.h"
#include "core/hexgrid/hex_grid.h"
#include "core/map/transmitter.h"
#include "core/transform/rigid2d.h"
#include "core/visibility/visibility_map.h"

namespace fleetmap {

// Visibility inferred along rays from the transmitters (ours, not the
// thesis': docs/method.md, "Visibility inferred along rays").
//
// Why it holds: with single reflections (thesis 2.1, Fig. 4.1) the path of a
// virtual transmitter's signal, unfolded at its wall, is the straight
// segment from the virtual transmitter to the receiver, and the receiver
// sees it when the segment crosses the wall's extent (a cone from the
// virtual transmitter) and no obstacle lies on the part of it inside the
// room; a physical transmitter is seen when the straight segment is free. So
// along every ray from a transmitter, visibility is monotone: where it is
// seen at range d, it is seen at every range between the wall (the
// transmitter itself, for a physical one) and d, on the same ray; where it
// is not seen at range d, it is not seen farther out. A map's hexagon that
// clearly saw a transmitter therefore also tells of the hexagons between it
// and the transmitter, and one that clearly did not see it of the hexagons
// behind it.
//
// RayInference walks, for every reliable transmitter of the map (position
// standard deviation at most reliable_max_std_m) and every hexagon with
// counters for it that are clear (H_ratio of eq. 3.12 at least 1 -
// h_threshold: seen; at most h_threshold: not seen), along the ray through
// the hexagon's centre from the transmitter's mean: seen, back towards the
// transmitter (never past it); not seen, away from it, unless seen_only; up
// to reach_m, in steps of a quarter of the hexagon side.
//
// Every hexagon it crosses that holds no counters of that transmitter in the
// map gets one visit's worth (W_Y = 1 or W_N = 1) if every ray that crossed
// it agrees, none if they disagree. The result holds only those inferred
// counters, never a hexagon's own; the map itself is unchanged. The rays
// start at the estimated transmitter and the estimated hexagons, so the
// inference is as good as the map; how far it reaches is the caller's choice
// (MatchingOptions::ray_reach_m).
//
// The two halves do not hold alike: "not seen behind" holds in any building
// of single reflections, while "seen towards the transmitter" holds only up
// to a virtual transmitter's wall, which the map does not know (walked past
// it, the ray infers "seen" in the room behind the wall). Which half is
// worth more on our maps is measured (docs/evaluation.md, "Idea tried:
// visibility inferred along rays"); seen_only uses the seen half alone,
// not_seen_only the other half alone.
struct RayInferenceOptions {
  double reach_m = 0.0;  // 0: nothing inferred
  bool seen_only = false;
  bool not_seen_only = false;  // the other half alone: "not seen" behind
  double h_threshold = 0.4;  // eq. 3.14's, which also says what is clear
  double reliable_max_std_m = 1.0;
};
VisibilityMap RayInference(const VisibilityMap& map, std::span<const Transmitter> transmitters,
                           const RayInferenceOptions& options);

// One visit's ray: a clear hexagon (source) of transmitter id and the
// hexagons its ray gave an inferred counter (those RayInference keeps, where
// the rays agree), nearest to the source first.
struct RayVisit {
  HexCell source;
  TransmitterId id = 0;
  std::vector<HexCell> reached;
};
struct RayInferenceResult {
  VisibilityMap inferred;        // RayInference's
  std::vector<RayVisit> visits;  // every source whose ray reached a hexagon
};
// RayInference with the visits that made it (for WithInferredOncePerVisit).
RayInferenceResult InferAlongRays(const VisibilityMap& map,
                                  std::span<const Transmitter> transmitters,
                                  const RayInferenceOptions& options);
// The visits moved by target_from_source on the fixed grid, as
// TransformVisibilityMap moves the cells (a ray's hexagons that land on one
// are listed once).
std::vector<RayVisit> TransformRayVisits(std::span<const RayVisit> visits, const HexGrid& grid,
                                         const Rigid2d& target_from_source);

// What one side of a comparison shows under a candidate: map (the user map,
// or the prior map moved into the user frame) with, for every association,
// the counters inferred for its transmitter (inferred: RayInference of the
// same map, moved likewise) added in the hexagons where the other side
// observed the associated transmitter and map holds no evidence of its own
// (W_Y + W_N > 0; added once where several associations name it). So an
// inferred counter is only ever compared with an observed one, never with
// another inferred one, and every compared hexagon rests on at least one
// visit. user_side: map holds the user's ids (Association::user_id), other
// the prior's; else the other way round.
VisibilityMap WithInferredWhereOtherObserved(const VisibilityMap& map,
                                             const VisibilityMap& inferred,
                                             const VisibilityMap& other,
                                             std::span<const Association> associations,
                                             bool user_side);

// WithInferredWhereOtherObserved with each visit weighed once (ours:
// docs/method.md, "Visibility inferred along rays"; MatchingOptions::
// ray_once_per_visit). A ray repeats its source's visit in every hexagon it
// reaches, so a wrong candidate's few chance agreements would count two or
// three times each. Here a visit (visits: of map, in map's frame) that the
// other side can already compare at its own hexagon (other observed the
// associated transmitter there) adds nothing; any other adds its inferred
// counter in one hexagon only: the nearest along its ray where other
// observed the associated transmitter and map holds no counter of its own.
// So every visit of map is compared at most once, directly or along its ray.
VisibilityMap WithInferredOncePerVisit(const VisibilityMap& map, const VisibilityMap& inferred,
                                       std::span<const RayVisit> visits, const VisibilityMap& other,
                                       std::span<const Association> associations, bool user_side);

}  // namespace fleetmap

#endif  // FLEETMAP_CORE_VISIBILITY_RAY_INFERENCE_H_

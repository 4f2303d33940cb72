#ifndef FLEETMAP_CORE_OCCUPANCY_ALTERNATING_MAPPER_H_
#define FLEETMAP_CORE_OCCUPANCY_ALTERNATING_MAPPER_H_

// Mapping and positioning in turns: patent 000, method 2200 (Fig. 22). Loopy
// BP SLAM maps the logs (RunGnssMapper, the paper's method); Bayesian shadow
// matching then localizes every receiver against that map, frozen, with the
// constant-velocity motion model (ShadowMatch, Figs. 21 and 25); and loopy
// BP maps the same readings again with each epoch's K particles drawn about
// its filtered position instead of about its fix ("upon converging, running
// belief propagation may update 3-D occupancy probabilities"). `rounds` such
// turns.
//
// Decisions (the patent names the steps, not these details; docs/gnss.md):
//  - a later round's particles are drawn from N(filtered mean, filtered
//    covariance + sigma_floor_m^2 I): the filter's own spread is narrow
//    exactly where it may have locked onto the wrong side of a street;
//  - every round starts loopy BP from the flat prior (no hot start from the
//    last map), so the readings are not counted twice in the map's prior;
//    only the particles move;
//  - shadow matching reads P(m = 1) of the last round's map, and 0.5 in
//    cells no ray of that round crossed.

#include <vector>

#include "core/occupancy/gnss_mapper.h"
#include "core/occupancy/shadow_matching.h"

namespace fleetmap::occupancy {

struct AlternatingMapperOptions {
  int rounds = 1;                // turns of shadow matching + loopy BP after the first loopy BP
  ShadowMatchingOptions shadow;  // its readings and covariance options: the mapper's
  double sigma_floor_m = 1.0;
  double unobserved_p = 0.5;
};

struct AlternatingMapperResult {
  // maps[0]: loopy BP from the fixes; maps[r]: after turn r.
  std::vector<GnssMapperResult> maps;
  // filtered[r - 1]: the shadow-matching positions of turn r, one per epoch
  // of maps[0].raw (an epoch the filter did not cover keeps the last map's
  // corrected position).
  std::vector<std::vector<PositionEstimate>> filtered;
};

// first: maps[0] when the caller has run RunGnssMapper with these very logs
// and options already (it is copied, not run again).
AlternatingMapperResult RunAlternatingMapper(const std::vector<ReceiverLog>& logs,
                                             const EnuOrigin& origin, const VoxelGrid& grid,
                                             const GnssMapperOptions& options,
                                             const AlternatingMapperOptions& alternating,
                                             const GnssMapperResult* first = nullptr);

// A loopy BP map as shadow matching's frozen map: P(m = 1) of the cell, or
// unobserved_p where the map has none.
OccupancyLookup FrozenMap(const LoopyBpResult& bp, double unobserved_p = 0.5);

}  // namespace fleetmap::occupancy

#endif  // FLEETMAP_CORE_OCCUPANCY_ALTERNATING_MAPPER_H_

#ifndef FLEETMAP_BENCH_MERGER_SETUP_H_
#define FLEETMAP_BENCH_MERGER_SETUP_H_

#include <string>
#include <vector>

#include "core/map/hybrid_map.h"
#include "core/matching/matching_options.h"
#include "core/scenario/scenario.h"
#include "idl/fleet.pb.h"

// What the merger benchmarks (bench/merger_benchmark, bench/fleet_benchmark)
// share: the configuration and the maps.
namespace fleetmap::bench {

// config/merger.txtpb of this source tree, the configuration fleetmap-merger
// runs with unless told otherwise, so that the benchmarks time the matching
// users get (its strict check stage, ambiguity test and outsupported rule),
// not the built-in thesis defaults. Exits with the loader's message when the
// file is missing or invalid.
proto::MergerConfig ShippedMergerConfig();

// `agents` maps of one synthetic world (core/simulation/synthetic_maps.h: 16
// transmitters, a disc of about `cells` hexagons of side 1 m, counters for
// every transmitter in every cell), each the whole world in its own random
// frame, ids agent00, agent01, ...; revision 1. Half of the transmitters have
// a visibility boundary across the disc, the others are seen everywhere:
// with all 16 bounded, re-binning the boundaries onto the other map's grid
// marks 14 % of the hexagons of the right alignment (125 of 894 at 10^3
// cells), above the shipped V_threshold of 0.1, and no agent would merge
// (docs/merger.md); with 8, 7 %.
std::vector<HybridMap> WorldViews(int cells, int agents);

// config/NAME.txtpb of this source tree read as matching options; exits
// with the loader's message when it is missing or invalid.
MatchingOptions ShippedMatchingOptions(const std::string& name);

// config/scenarios/NAME.txtpb of this source tree; exits with the loader's
// message when it is missing or invalid.
Scenario ShippedScenario(const std::string& name);

}  // namespace fleetmap::bench

#endif  // FLEETMAP_BENCH_MERGER_SETUP_H_

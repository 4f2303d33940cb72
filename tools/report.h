#ifndef FLEETMAP_TOOLS_REPORT_H_
#define FLEETMAP_TOOLS_REPORT_H_

#include <string>

#include <nlohmann/json.hpp>

#include "core/map/hybrid_map.h"
#include "core/matching/map_matcher.h"

namespace fleetmap::tools {

// Machine-readable forms of results printed by the CLI (`--json`).
nlohmann::json ToJson(const Rigid2d& transform);
nlohmann::json ToJson(const MatchResult& result, const MatchingOptions& options);
nlohmann::json MapSummaryJson(const HybridMap& map, double reliable_max_std_m);

// Human-readable forms.
std::string MatchText(const MatchResult& result, const MatchingOptions& options);
std::string MapSummaryText(const HybridMap& map, double reliable_max_std_m);

}  // namespace fleetmap::tools

#endif  // FLEETMAP_TOOLS_REPORT_H_

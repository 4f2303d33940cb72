#ifndef FLEETMAP_TOOLS_MATCHING_FLAGS_H_
#define FLEETMAP_TOOLS_MATCHING_FLAGS_H_

#include <functional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "core/common/result.h"
#include "core/matching/matching_options.h"

namespace fleetmap::tools {

// The matching options a subcommand takes on its command line.
struct MatchingFlags {
  std::string config_path;
  std::string method;
  std::string mismatch_test;
  bool no_check = false;
  MatchingOptions values;  // flag values; applied only where a flag is given
  // One per numeric flag: copies its value from `values` into the options
  // when the flag was given (ResolveMatchingOptions).
  std::vector<std::function<void(const CLI::App&, const MatchingOptions&, MatchingOptions&)>> apply;
};

// Adds --config, --method, --nt, --reliable-std, --distance, --rotation-step,
// --list-size, --h-threshold, --v-threshold, --min-common, --min-informative,
// --min-common-fraction, --mismatch-test, --bayes-factor, --outsupported-distance,
// --mismatch-tolerance, --association-margin, --duplicate-distance,
// --separation-association-slack, --ray-reach, --ray-seen-only,
// --ray-not-seen-only, --min-observed-common, --ray-once-per-visit,
// --area-weighted-move, --[no-]informative-by-base-rate and --no-check.
void AddMatchingFlags(CLI::App& cmd, MatchingFlags& flags);

// Defaults, then the --config file, then the flags given; validated.
Result<MatchingOptions> ResolveMatchingOptions(const MatchingFlags& flags, const CLI::App& cmd);

}  // namespace fleetmap::tools

#endif  // FLEETMAP_TOOLS_MATCHING_FLAGS_H_

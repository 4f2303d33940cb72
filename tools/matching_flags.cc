#include "tools/matching_flags.h"

#include "core/io/options_file.h"

namespace fleetmap::tools {

namespace {

// A flag that sets one numeric field of MatchingOptions: registered with the
// field's default as its shown default, and applied by ResolveMatchingOptions
// only when given, so the list below is the one place a flag is named.
template <typename T>
void AddValueFlag(CLI::App& cmd, MatchingFlags& flags, const std::string& name,
                  T MatchingOptions::*field, const std::string& help) {
  const MatchingOptions defaults;
  cmd.add_option(name, flags.values.*field, help)->default_str(std::to_string(defaults.*field));
  flags.apply.push_back(
      [name, field](const CLI::App& given, const MatchingOptions& values, MatchingOptions& out) {
        if (given.count(name) > 0) out.*field = values.*field;
      });
}

}  // namespace

void AddMatchingFlags(CLI::App& cmd, MatchingFlags& flags) {
  cmd.add_option("--config", flags.config_path,
                 "matching options (text-format fleetmap.proto.MatchingOptions, e.g. "
                 "config/matching.txtpb); the flags below override it")
      ->check(CLI::ExistingFile);
  cmd.add_option("--method", flags.method, "classical method")
      ->check(CLI::IsMember({"standard", "rotation"}));
  using O = MatchingOptions;
  AddValueFlag(cmd, flags, "--nt", &O::nt, "standard method: transmitters NT (2..6)");
  AddValueFlag(cmd, flags, "--reliable-std", &O::reliable_max_std_m,
               "max position std of transmitters used for matching, m");
  AddValueFlag(cmd, flags, "--distance", &O::association_distance_m,
               "association distance threshold, m");
  AddValueFlag(cmd, flags, "--rotation-step", &O::rotation_step_deg,
               "rotation method: sweep step, degrees");
  AddValueFlag(cmd, flags, "--list-size", &O::max_list_size, "N_list: candidates tried at most");
  AddValueFlag(cmd, flags, "--h-threshold", &O::h_threshold, "H_threshold of eq. 3.14");
  AddValueFlag(cmd, flags, "--v-threshold", &O::v_threshold, "V_threshold of the check stage");
  AddValueFlag(cmd, flags, "--min-common", &O::min_common_cells,
               "common hexagons needed to judge a candidate");
  AddValueFlag(cmd, flags, "--min-informative", &O::min_informative_cells,
               "informative hexagons (a transmitter not seen) needed to judge a candidate");
  AddValueFlag(cmd, flags, "--min-common-fraction", &O::min_common_fraction,
               "compared hexagons needed, as a share of the smaller map's hexagons [0, 1]");
  cmd.add_option("--mismatch-test", flags.mismatch_test,
                 "how a compared hexagon is marked: h-threshold (eq. 3.14) or bayes-factor")
      ->check(CLI::IsMember({"h-threshold", "bayes-factor"}));
  AddValueFlag(cmd, flags, "--bayes-factor", &O::bayes_factor,
               "bayes-factor test: the factor that marks a hexagon (> 1)");
  AddValueFlag(cmd, flags, "--outsupported-distance", &O::outsupported_distance_m,
               "> 0: never accept a candidate that another listed candidate, placing the "
               "prior this far (m) elsewhere, out-associates");
  AddValueFlag(cmd, flags, "--mismatch-tolerance", &O::mismatch_tolerance_rings,
               "a hexagon is marked only if the disagreement holds against the other map's "
               "hexagons within this many rings (0..3)");
  AddValueFlag(cmd, flags, "--association-margin", &O::association_margin,
               "> 0: refuse a candidate with an associated pair that a transmitter of the other "
               "map within this factor of the pair's distance could replace (>= 1)");
  AddValueFlag(cmd, flags, "--duplicate-distance", &O::duplicate_distance_m,
               "> 0: refuse a candidate that leaves a transmitter of each map unassociated "
               "closer than this (m)");
  AddValueFlag(cmd, flags, "--separation-association-slack", &O::separation_association_slack,
               "separated selection: a candidate elsewhere that associates this many fewer "
               "transmitters than the chosen one still counts against it (0: as many)");
  AddValueFlag(cmd, flags, "--ray-reach", &O::ray_reach_m,
               "> 0: also compare what each map's clear hexagons imply along the rays from its "
               "transmitters, up to this far (m): seen towards the transmitter, not seen behind");
  cmd.add_flag("--ray-seen-only", flags.values.ray_seen_only,
               "--ray-reach: infer only seen, towards the transmitter, not not-seen behind");
  cmd.add_flag("--ray-not-seen-only", flags.values.ray_not_seen_only,
               "--ray-reach: infer only not seen, behind a hexagon, not seen towards the "
               "transmitter");
  AddValueFlag(cmd, flags, "--min-observed-common", &O::min_observed_common_cells,
               "--ray-reach: hexagons that both maps observed (compared without an inferred "
               "ratio) needed to judge a candidate (0: off)");
  cmd.add_flag("--ray-once-per-visit", flags.values.ray_once_per_visit,
               "--ray-reach: compare every visit at most once (at its own hexagon, else at the "
               "nearest along its ray), not in every hexagon its ray reached");
  cmd.add_flag("--area-weighted-move", flags.values.area_weighted_move,
               "compare the prior map moved by area (each hexagon the area-weighted mean of the "
               "prior hexagons over it) instead of by hexagon centre (3.3.2)");
  cmd.add_flag("--informative-by-base-rate,!--no-informative-by-base-rate",
               flags.values.informative_by_base_rate,
               "judge a usually unseen transmitter's hexagons informative where it is seen, not "
               "where it is not seen (--no-…: as every other transmitter's)");
  cmd.add_flag("--no-check", flags.no_check, "take the first candidate (no check stage)");
}

Result<MatchingOptions> ResolveMatchingOptions(const MatchingFlags& flags, const CLI::App& cmd) {
  MatchingOptions options;
  if (!flags.config_path.empty()) {
    Result<MatchingOptions> loaded = ReadMatchingOptionsFile(flags.config_path);
    if (!loaded) return Error(loaded.error());
    options = *loaded;
  }
  if (cmd.count("--method") > 0) {
    options.method =
        flags.method == "rotation" ? MatchingMethod::kRotation : MatchingMethod::kStandard;
  }
  for (const auto& apply : flags.apply) apply(cmd, flags.values, options);
  if (cmd.count("--mismatch-test") > 0) {
    options.mismatch_test = flags.mismatch_test == "bayes-factor"
                                ? MatchingOptions::MismatchTest::kBayesFactor
                                : MatchingOptions::MismatchTest::kHThreshold;
  }
  if (cmd.count("--area-weighted-move") > 0) options.area_weighted_move = true;
  if (cmd.count("--ray-seen-only") > 0) options.ray_seen_only = true;
  if (cmd.count("--ray-once-per-visit") > 0) options.ray_once_per_visit = true;
  if (cmd.count("--ray-not-seen-only") > 0) options.ray_not_seen_only = true;
  if (cmd.count("--informative-by-base-rate") > 0) {
    options.informative_by_base_rate = flags.values.informative_by_base_rate;
  }
  if (flags.no_check) options.check_stage = false;
  if (Status valid = options.Validate(); !valid) return Error(valid.error());
  return options;
}

}  // namespace fleetmap::tools

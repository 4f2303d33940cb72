#include "tools/matching_flags.h"

#include "core/io/options_file.h"

namespace fleetmap::tools {

void AddMatchingFlags(CLI::App& cmd, MatchingFlags& flags) {
  const MatchingOptions defaults;
  cmd.add_option("--config", flags.config_path,
                 "matching options (text-format fleetmap.proto.MatchingOptions, e.g. "
                 "config/matching.txtpb); the flags below override it")
      ->check(CLI::ExistingFile);
  cmd.add_option("--method", flags.method, "classical method")
      ->check(CLI::IsMember({"standard", "rotation"}));
  cmd.add_option("--nt", flags.values.nt, "standard method: transmitters NT (2..6)")
      ->default_str(std::to_string(defaults.nt));
  cmd.add_option("--reliable-std", flags.values.reliable_max_std_m,
                 "max position std of transmitters used for matching, m")
      ->default_str(std::to_string(defaults.reliable_max_std_m));
  cmd.add_option("--distance", flags.values.association_distance_m,
                 "association distance threshold, m")
      ->default_str(std::to_string(defaults.association_distance_m));
  cmd.add_option("--rotation-step", flags.values.rotation_step_deg,
                 "rotation method: sweep step, degrees")
      ->default_str(std::to_string(defaults.rotation_step_deg));
  cmd.add_option("--list-size", flags.values.max_list_size, "N_list: candidates tried at most")
      ->default_str(std::to_string(defaults.max_list_size));
  cmd.add_option("--h-threshold", flags.values.h_threshold, "H_threshold of eq. 3.14")
      ->default_str(std::to_string(defaults.h_threshold));
  cmd.add_option("--v-threshold", flags.values.v_threshold, "V_threshold of the check stage")
      ->default_str(std::to_string(defaults.v_threshold));
  cmd.add_option("--min-common", flags.values.min_common_cells,
                 "common hexagons needed to judge a candidate")
      ->default_str(std::to_string(defaults.min_common_cells));
  cmd.add_option("--min-informative", flags.values.min_informative_cells,
                 "informative hexagons (a transmitter not seen) needed to judge a candidate")
      ->default_str(std::to_string(defaults.min_informative_cells));
  cmd.add_option("--min-common-fraction", flags.values.min_common_fraction,
                 "compared hexagons needed, as a share of the smaller map's hexagons [0, 1]")
      ->default_str(std::to_string(defaults.min_common_fraction));
  cmd.add_option("--mismatch-test", flags.mismatch_test,
                 "how a compared hexagon is marked: h-threshold (eq. 3.14) or bayes-factor")
      ->check(CLI::IsMember({"h-threshold", "bayes-factor"}));
  cmd.add_option("--bayes-factor", flags.values.bayes_factor,
                 "bayes-factor test: the factor that marks a hexagon (> 1)")
      ->default_str(std::to_string(defaults.bayes_factor));
  cmd.add_option("--outsupported-distance", flags.values.outsupported_distance_m,
                 "> 0: never accept a candidate that another listed candidate, placing the "
                 "prior this far (m) elsewhere, out-associates")
      ->default_str(std::to_string(defaults.outsupported_distance_m));
  cmd.add_option("--mismatch-tolerance", flags.values.mismatch_tolerance_rings,
                 "a hexagon is marked only if the disagreement holds against the other map's "
                 "hexagons within this many rings (0..3)")
      ->default_str(std::to_string(defaults.mismatch_tolerance_rings));
  cmd.add_option("--association-margin", flags.values.association_margin,
                 "> 0: refuse a candidate with an associated pair that a transmitter of the other "
                 "map within this factor of the pair's distance could replace (>= 1)")
      ->default_str(std::to_string(defaults.association_margin));
  cmd.add_option("--duplicate-distance", flags.values.duplicate_distance_m,
                 "> 0: refuse a candidate that leaves a transmitter of each map unassociated "
                 "closer than this (m)")
      ->default_str(std::to_string(defaults.duplicate_distance_m));
  cmd.add_flag("--area-weighted-move", flags.values.area_weighted_move,
               "compare the prior map moved by area (each hexagon the area-weighted mean of the "
               "prior hexagons over it) instead of by hexagon centre (3.3.2)");
  cmd.add_flag("--no-check", flags.no_check, "take the first candidate (no check stage)");
}

Result<MatchingOptions> ResolveMatchingOptions(const MatchingFlags& flags, const CLI::App& cmd) {
  MatchingOptions options;
  if (!flags.config_path.empty()) {
    Result<MatchingOptions> loaded = ReadMatchingOptionsFile(flags.config_path);
    if (!loaded) return Error(loaded.error());
    options = *loaded;
  }
  const auto given = [&](const char* name) { return cmd.count(name) > 0; };
  const MatchingOptions& v = flags.values;
  if (given("--method")) {
    options.method =
        flags.method == "rotation" ? MatchingMethod::kRotation : MatchingMethod::kStandard;
  }
  if (given("--nt")) options.nt = v.nt;
  if (given("--reliable-std")) options.reliable_max_std_m = v.reliable_max_std_m;
  if (given("--distance")) options.association_distance_m = v.association_distance_m;
  if (given("--rotation-step")) options.rotation_step_deg = v.rotation_step_deg;
  if (given("--list-size")) options.max_list_size = v.max_list_size;
  if (given("--h-threshold")) options.h_threshold = v.h_threshold;
  if (given("--v-threshold")) options.v_threshold = v.v_threshold;
  if (given("--min-common")) options.min_common_cells = v.min_common_cells;
  if (given("--min-informative")) options.min_informative_cells = v.min_informative_cells;
  if (given("--min-common-fraction")) options.min_common_fraction = v.min_common_fraction;
  if (given("--mismatch-test")) {
    options.mismatch_test = flags.mismatch_test == "bayes-factor"
                                ? MatchingOptions::MismatchTest::kBayesFactor
                                : MatchingOptions::MismatchTest::kHThreshold;
  }
  if (given("--bayes-factor")) options.bayes_factor = v.bayes_factor;
  if (given("--outsupported-distance")) {
    options.outsupported_distance_m = v.outsupported_distance_m;
  }
  if (given("--mismatch-tolerance")) {
    options.mismatch_tolerance_rings = v.mismatch_tolerance_rings;
  }
  if (given("--area-weighted-move")) options.area_weighted_move = true;
  if (given("--association-margin")) options.association_margin = v.association_margin;
  if (given("--duplicate-distance")) options.duplicate_distance_m = v.duplicate_distance_m;
  if (flags.no_check) options.check_stage = false;
  if (Status valid = options.Validate(); !valid) return Error(valid.error());
  return options;
}

}  // namespace fleetmap::tools

#include <iostream>
#include <memory>
#include <string>

#include "core/io/map_file.h"
#include "core/io/options_file.h"
#include "core/matching/map_combiner.h"
#include "core/matching/map_matcher.h"
#include "tools/commands.h"
#include "tools/report.h"

namespace fleetmap::tools {
namespace {

struct MatchArgs {
  std::string user_path;
  std::string prior_path;
  std::string config_path;
  std::string method;
  std::string output_path;
  bool no_check = false;
  bool json = false;
  MatchingOptions flags;  // values of the option flags; applied only if given
};

int RunMatch(const MatchArgs& args, const CLI::App& cmd) {
  MatchingOptions options;
  if (!args.config_path.empty()) {
    Result<MatchingOptions> loaded = ReadMatchingOptionsFile(args.config_path);
    if (!loaded) {
      std::cerr << "fleetmap match: " << loaded.error() << "\n";
      return 1;
    }
    options = *loaded;
  }
  const auto given = [&](const char* name) { return cmd.count(name) > 0; };
  if (given("--method")) {
    options.method =
        args.method == "rotation" ? MatchingMethod::kRotation : MatchingMethod::kStandard;
  }
  if (given("--nt")) options.nt = args.flags.nt;
  if (given("--reliable-std")) options.reliable_max_std_m = args.flags.reliable_max_std_m;
  if (given("--distance")) options.association_distance_m = args.flags.association_distance_m;
  if (given("--rotation-step")) options.rotation_step_deg = args.flags.rotation_step_deg;
  if (given("--list-size")) options.max_list_size = args.flags.max_list_size;
  if (given("--h-threshold")) options.h_threshold = args.flags.h_threshold;
  if (given("--v-threshold")) options.v_threshold = args.flags.v_threshold;
  if (given("--min-common")) options.min_common_cells = args.flags.min_common_cells;
  if (args.no_check) options.check_stage = false;
  if (Status valid = options.Validate(); !valid) {
    std::cerr << "fleetmap match: " << valid.error() << "\n";
    return 1;
  }

  Result<HybridMap> user = ReadMapFile(args.user_path);
  if (!user) {
    std::cerr << "fleetmap match: " << user.error() << "\n";
    return 1;
  }
  Result<HybridMap> prior = ReadMapFile(args.prior_path);
  if (!prior) {
    std::cerr << "fleetmap match: " << prior.error() << "\n";
    return 1;
  }
  Result<MatchResult> result = MatchMaps(*user, *prior, options);
  if (!result) {
    std::cerr << "fleetmap match: " << args.user_path << " vs " << args.prior_path << ": "
              << result.error() << "\n";
    return 1;
  }

  nlohmann::json json = ToJson(*result, options);
  std::string written;
  if (!args.output_path.empty()) {
    if (result->verdict == MatchVerdict::kMerged) {
      const HybridMap combined = CombineMaps(*user, *prior, result->user_from_prior,
                                             result->associations, options.particle_grid_m);
      if (Status s = WriteMapFile(combined, args.output_path); !s) {
        std::cerr << "fleetmap match: " << s.error() << "\n";
        return 1;
      }
      written = "combined map written to " + args.output_path + " (" +
                std::to_string(combined.transmitters.size()) + " transmitters, " +
                std::to_string(combined.visibility.num_cells()) + " hexagons)\n";
      json["combined_map"] = args.output_path;
    } else {
      written = "no combined map written: verdict " +
                std::string(MatchVerdictName(result->verdict)) + "\n";
      json["combined_map"] = nullptr;
    }
  }
  if (args.json) {
    std::cout << json.dump(2) << "\n";
  } else {
    std::cout << "user:  " << args.user_path << " (agent \"" << user->agent_id << "\", "
              << user->transmitters.size() << " transmitters, " << user->visibility.num_cells()
              << " hexagons of " << user->visibility.hex_side_m() << " m)\n";
    std::cout << "prior: " << args.prior_path << " (agent \"" << prior->agent_id << "\", "
              << prior->transmitters.size() << " transmitters, " << prior->visibility.num_cells()
              << " hexagons of " << prior->visibility.hex_side_m() << " m)\n";
    std::cout << MatchText(*result, options) << written;
  }
  return 0;
}

}  // namespace

void RegisterMatchCommand(CLI::App& app, int& exit_code) {
  auto args = std::make_shared<MatchArgs>();
  const MatchingOptions defaults;
  CLI::App* cmd = app.add_subcommand(
      "match",
      "Match a prior map onto a user map (thesis 3.3): classical method, then the visibility "
      "check stage; prints the result and optionally writes the combined map.");
  cmd->add_option("USER", args->user_path, "user map file (.fmap or .txtpb)")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("PRIOR", args->prior_path, "prior map file, moved into the user frame")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("--config", args->config_path,
                  "matching options (text-format fleetmap.proto.MatchingOptions, e.g. "
                  "config/matching.txtpb); flags below override it")
      ->check(CLI::ExistingFile);
  cmd->add_option("--method", args->method, "classical method")
      ->check(CLI::IsMember({"standard", "rotation"}));
  cmd->add_option("--nt", args->flags.nt, "standard method: transmitters NT (2..6)")
      ->default_str(std::to_string(defaults.nt));
  cmd->add_option("--reliable-std", args->flags.reliable_max_std_m,
                  "max position std of transmitters used for matching, m")
      ->default_str(std::to_string(defaults.reliable_max_std_m));
  cmd->add_option("--distance", args->flags.association_distance_m,
                  "association distance threshold, m")
      ->default_str(std::to_string(defaults.association_distance_m));
  cmd->add_option("--rotation-step", args->flags.rotation_step_deg,
                  "rotation method: sweep step, degrees")
      ->default_str(std::to_string(defaults.rotation_step_deg));
  cmd->add_option("--list-size", args->flags.max_list_size, "N_list: candidates tried at most")
      ->default_str(std::to_string(defaults.max_list_size));
  cmd->add_option("--h-threshold", args->flags.h_threshold, "H_threshold of eq. 3.14")
      ->default_str(std::to_string(defaults.h_threshold));
  cmd->add_option("--v-threshold", args->flags.v_threshold, "V_threshold of the check stage")
      ->default_str(std::to_string(defaults.v_threshold));
  cmd->add_option("--min-common", args->flags.min_common_cells,
                  "common hexagons needed to judge a candidate")
      ->default_str(std::to_string(defaults.min_common_cells));
  cmd->add_flag("--no-check", args->no_check, "take the first candidate (no check stage)");
  cmd->add_flag("--json", args->json, "print the result as JSON");
  cmd->add_option("-o,--output", args->output_path,
                  "write the combined map here when merged (.txtpb: text format)");
  cmd->callback([args, cmd, &exit_code] { exit_code = RunMatch(*args, *cmd); });
}

}  // namespace fleetmap::tools

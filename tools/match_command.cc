#include <iostream>
#include <memory>
#include <string>

#include "core/io/map_file.h"
#include "core/matching/map_combiner.h"
#include "core/matching/map_matcher.h"
#include "tools/commands.h"
#include "tools/matching_flags.h"
#include "tools/report.h"

namespace fleetmap::tools {
namespace {

struct MatchArgs {
  std::string user_path;
  std::string prior_path;
  std::string output_path;
  bool json = false;
  MatchingFlags matching;
};

int RunMatch(const MatchArgs& args, const CLI::App& cmd) {
  const Result<MatchingOptions> resolved = ResolveMatchingOptions(args.matching, cmd);
  if (!resolved) {
    std::cerr << "fleetmap match: " << resolved.error() << "\n";
    return 1;
  }
  const MatchingOptions& options = *resolved;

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
  AddMatchingFlags(*cmd, args->matching);
  cmd->add_flag("--json", args->json, "print the result as JSON");
  cmd->add_option("-o,--output", args->output_path,
                  "write the combined map here when merged (.txtpb: text format)");
  cmd->callback([args, cmd, &exit_code] { exit_code = RunMatch(*args, *cmd); });
}

}  // namespace fleetmap::tools

#include <iostream>
#include <memory>
#include <string>

#include "core/io/map_file.h"
#include "core/matching/matching_options.h"
#include "tools/cli_checks.h"
#include "tools/commands.h"
#include "tools/report.h"

namespace fleetmap::tools {

void RegisterInspectCommand(CLI::App& app, int& exit_code) {
  struct Args {
    std::string path;
    bool json = false;
    double reliable_std = MatchingOptions{}.reliable_max_std_m;
  };
  auto args = std::make_shared<Args>();
  CLI::App* cmd = app.add_subcommand("inspect", "Validate a map file and summarize it.");
  cmd->add_option("MAP", args->path, "map file (.fmap, .txtpb or .json)")->required();
  cmd->add_option("--reliable-std", args->reliable_std,
                  "std threshold used to flag transmitters as reliable, m")
      ->check(AtLeast(0.0, false, "as reliable_max_std_m of the matching options"))
      ->capture_default_str();
  cmd->add_flag("--json", args->json, "print the summary as JSON");
  cmd->callback([args, &exit_code] {
    Result<HybridMap> map = ReadMapFile(args->path);
    if (!map) {
      std::cerr << "fleetmap inspect: " << map.error() << "\n";
      exit_code = 1;
      return;
    }
    if (args->json) {
      std::cout << MapSummaryJson(*map, args->reliable_std).dump(2) << "\n";
    } else {
      std::cout << args->path << ": " << MapSummaryText(*map, args->reliable_std);
    }
    exit_code = 0;
  });
}

void RegisterConvertCommand(CLI::App& app, int& exit_code) {
  struct Args {
    std::string in, out;
  };
  auto args = std::make_shared<Args>();
  CLI::App* cmd = app.add_subcommand(
      "convert",
      "Read a map file and write it in the form OUT's name gives: .txtpb (protobuf text), .json "
      "(protobuf JSON mapping, e.g. for Python), anything else binary (docs/map-format.md).");
  cmd->add_option("IN", args->in, "map file to read (.fmap, .txtpb or .json)")->required();
  cmd->add_option("OUT", args->out, "map file to write, atomically")->required();
  cmd->callback([args, &exit_code] {
    Result<HybridMap> map = ReadMapFile(args->in);
    if (!map) {
      std::cerr << "fleetmap convert: " << map.error() << "\n";
      exit_code = 1;
      return;
    }
    if (Status s = WriteMapFile(*map, args->out); !s) {
      std::cerr << "fleetmap convert: " << s.error() << "\n";
      exit_code = 1;
      return;
    }
    std::cout << "wrote " << args->out << "\n";
    exit_code = 0;
  });
}

}  // namespace fleetmap::tools

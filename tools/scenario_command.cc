#include <iostream>
#include <memory>
#include <string>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "core/io/map_file.h"
#include "core/scenario/scenario.h"
#include "core/scenario/scenario_geometry.h"
#include "tools/cli_checks.h"
#include "tools/commands.h"

namespace fleetmap::tools {

void RegisterScenarioCommand(CLI::App& app, int& exit_code) {
  struct Args {
    std::string path;
    double hex_side_m = 1.0;
    std::string true_map_path;
    bool json = false;
  };
  auto args = std::make_shared<Args>();
  CLI::App* cmd = app.add_subcommand(
      "scenario",
      "Validate a scenario file, list its physical and virtual transmitters with the share of "
      "the walkable area that sees each, its tracks, and optionally write its true hybrid map.");
  cmd->add_option("SCENARIO", args->path, "scenario file (config/scenarios/*.txtpb)")->required();
  cmd->add_option("--hex-side", args->hex_side_m, "hexagon side of the true map, m")
      ->capture_default_str()
      ->check(AtLeast(0.0, false, "a hexagon needs a size"));
  cmd->add_option("--true-map", args->true_map_path,
                  "write the true hybrid map (ideal visibility, true positions) here");
  cmd->add_flag("--json", args->json, "print the summary as JSON");
  cmd->callback([args, &exit_code] {
    Result<Scenario> scenario = ReadScenarioFile(args->path);
    if (!scenario) {
      std::cerr << "fleetmap scenario: " << scenario.error() << "\n";
      exit_code = 1;
      return;
    }
    const ScenarioGeometry geometry(*scenario);
    const HybridMap truth = geometry.TrueMap(args->hex_side_m);
    const auto totals = truth.visibility.Totals();
    nlohmann::json json{{"name", scenario->name},
                        {"segments", scenario->segments.size()},
                        {"obstacles", scenario->obstacles.size()},
                        {"hex_side_m", args->hex_side_m},
                        {"walkable_cells", truth.visibility.num_cells()}};
    std::string text =
        fmt::format("{}: {}\n{} segments, {} obstacles; {} walkable hexagons of {} m\n",
                    scenario->name, scenario->description, scenario->segments.size(),
                    scenario->obstacles.size(), truth.visibility.num_cells(), args->hex_side_m);
    text += fmt::format("transmitters:\n  {:>4}  {:<10}  {:<8}  {:>18}  {:>8}\n", "id", "name",
                        "kind", "position (m)", "seen in");
    nlohmann::json txs = nlohmann::json::array();
    for (const SceneTransmitter& t : geometry.transmitters()) {
      const auto it = totals.find(t.id);
      const double share =
          it == totals.end() ? 0.0 : it->second.first / (it->second.first + it->second.second);
      text += fmt::format("  {:>4}  {:<10}  {:<8}  ({:>7.2f}, {:>7.2f})  {:>7.1f}%\n", t.id, t.name,
                          t.is_virtual ? "virtual" : "physical", t.position.x(), t.position.y(),
                          100.0 * share);
      txs.push_back({{"id", t.id},
                     {"name", t.name},
                     {"virtual", t.is_virtual},
                     {"position_m", {t.position.x(), t.position.y()}},
                     {"seen_share", share}});
    }
    json["transmitters"] = txs;
    text += "tracks:\n";
    nlohmann::json tracks = nlohmann::json::array();
    for (const ScenarioTrack& t : scenario->tracks) {
      text += fmt::format("  {:>3}  {:<24}  {:>6.1f} m  {:>6.1f} s\n", t.id, t.name, t.LengthM(),
                          t.LengthM() / t.speed_mps);
      tracks.push_back(
          {{"id", t.id}, {"name", t.name}, {"length_m", t.LengthM()}, {"speed_mps", t.speed_mps}});
    }
    json["tracks"] = tracks;
    if (!args->true_map_path.empty()) {
      if (Status s = WriteMapFile(truth, args->true_map_path); !s) {
        std::cerr << "fleetmap scenario: " << s.error() << "\n";
        exit_code = 1;
        return;
      }
      text += "true map written to " + args->true_map_path + "\n";
      json["true_map"] = args->true_map_path;
    }
    std::cout << (args->json ? json.dump(2) + "\n" : text);
    exit_code = 0;
  });
}

}  // namespace fleetmap::tools

#include <iostream>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "core/io/map_file.h"
#include "core/matching/map_combiner.h"
#include "core/matching/map_matcher.h"
#include "core/scenario/scenario.h"
#include "core/scenario/scenario_geometry.h"
#include "tools/cli_checks.h"
#include "tools/commands.h"
#include "tools/matching_flags.h"
#include "tools/render/map_renderer.h"

namespace fleetmap::tools {
namespace {

struct RenderArgs {
  std::string output;
  int panel_px = 640;
  std::optional<TransmitterId> transmitter;
  // scenario
  std::string scenario_path;
  std::string transmitter_name;
  double hex_side_m = 1.0;
  // map
  std::string map_path;
  // match
  std::string user_path;
  std::string prior_path;
  MatchingFlags matching;
};

int Fail(const std::string& message) {
  std::cerr << "fleetmap render: " << message << "\n";
  return 1;
}

int Finish(std::span<const render::Panel> panels, const RenderArgs& args) {
  if (Status s = render::RenderPanels(panels, args.output, args.panel_px); !s)
    return Fail(s.error());
  std::cout << "wrote " << args.output << "\n";
  return 0;
}

// --transmitter names one of the map's transmitters, or is not given.
Status CheckTransmitter(const HybridMap& map, const std::string& path,
                        std::optional<TransmitterId> id) {
  if (!id || map.FindTransmitter(*id) != nullptr) return {};
  return Error(fmt::format("{}: --transmitter: no transmitter with id {} (see fleetmap inspect)",
                           path, *id));
}

int RenderScenario(const RenderArgs& args) {
  Result<Scenario> scenario = ReadScenarioFile(args.scenario_path);
  if (!scenario) return Fail(scenario.error());
  const ScenarioGeometry geometry(*scenario);
  render::Panel panel{scenario->name, &geometry, nullptr, std::nullopt, true};
  std::optional<HybridMap> truth;
  if (!args.transmitter_name.empty()) {
    for (const SceneTransmitter& t : geometry.transmitters()) {
      if (t.name == args.transmitter_name) panel.visibility_of = t.id;
    }
    if (!panel.visibility_of) {
      return Fail(args.scenario_path + ": --transmitter: no transmitter named \"" +
                  args.transmitter_name + "\" (see fleetmap scenario)");
    }
    truth = geometry.TrueMap(args.hex_side_m);
    panel.map = &*truth;
    panel.draw_tracks = false;
    panel.title += ": true visibility of " + args.transmitter_name;
  }
  return Finish(std::span(&panel, 1), args);
}

int RenderMap(const RenderArgs& args) {
  Result<HybridMap> map = ReadMapFile(args.map_path);
  if (!map) return Fail(map.error());
  if (Status s = CheckTransmitter(*map, args.map_path, args.transmitter); !s)
    return Fail(s.error());
  render::Panel panel{args.map_path, nullptr, &*map, args.transmitter, false};
  return Finish(std::span(&panel, 1), args);
}

int RenderMatch(const RenderArgs& args, const CLI::App& cmd) {
  const Result<MatchingOptions> options = ResolveMatchingOptions(args.matching, cmd);
  if (!options) return Fail(options.error());
  Result<HybridMap> user = ReadMapFile(args.user_path);
  if (!user) return Fail(user.error());
  if (Status s = CheckTransmitter(*user, args.user_path, args.transmitter); !s)
    return Fail(s.error());
  Result<HybridMap> prior = ReadMapFile(args.prior_path);
  if (!prior) return Fail(prior.error());
  const Result<MatchResult> result = MatchMaps(*user, *prior, *options);
  if (!result) return Fail(result.error());
  // The prior panel shows the prior transmitter associated with the chosen
  // user transmitter, when there is one.
  std::optional<TransmitterId> prior_transmitter;
  for (const Association& a : result->associations) {
    if (args.transmitter && a.user_id == *args.transmitter) prior_transmitter = a.prior_id;
  }
  std::vector<render::Panel> panels{
      {"user (" + user->agent_id + ")", nullptr, &*user, args.transmitter, false},
      {"prior (" + prior->agent_id + ", own frame)", nullptr, &*prior, prior_transmitter, false}};
  std::optional<HybridMap> combined;
  if (result->verdict == MatchVerdict::kMerged) {
    combined = CombineMaps(*user, *prior, result->user_from_prior, result->associations,
                           options->particle_grid_m);
    const auto v = result->mismatch.v_ratio();
    panels.push_back({"combined: " + std::string(MatchVerdictName(result->verdict)) +
                          (v ? ", V_ratio " + std::to_string(*v).substr(0, 5) : ""),
                      nullptr, &*combined, args.transmitter, false});
  }
  std::cout << "verdict: " << MatchVerdictName(result->verdict) << ": " << result->reason << "\n";
  return Finish(panels, args);
}

}  // namespace

void RegisterRenderCommand(CLI::App& app, int& exit_code) {
  auto args = std::make_shared<RenderArgs>();
  CLI::App* render = app.add_subcommand(
      "render", "Draw a scenario, a hybrid map or a match to PNG or SVG (by the output's name).");
  render->require_subcommand(1);
  const auto common = [args](CLI::App* cmd) {
    cmd->add_option("-o,--output", args->output, "picture to write (.png or .svg)")->required();
    cmd->add_option("--panel-px", args->panel_px, "size of one panel, pixels")
        ->capture_default_str()
        ->check(CLI::Range(64, 8192));
  };

  CLI::App* scenario =
      render->add_subcommand("scenario",
                             "Walls, obstacles, physical and virtual transmitters and tracks; with "
                             "--transmitter, that transmitter's true visibility on hexagons.");
  scenario->add_option("SCENARIO", args->scenario_path, "scenario file")->required();
  scenario->add_option("--transmitter", args->transmitter_name, "e.g. vTx3");
  scenario->add_option("--hex-side", args->hex_side_m, "hexagon side, m")
      ->capture_default_str()
      ->check(AtLeast(0.0, false, "a hexagon needs a size"));
  common(scenario);
  scenario->callback([args, &exit_code] { exit_code = RenderScenario(*args); });

  CLI::App* map = render->add_subcommand(
      "map", "Transmitter clouds and means, and the hexagon visibility of --transmitter.");
  map->add_option("MAP", args->map_path, "map file")->required();
  map->add_option("--transmitter", args->transmitter, "transmitter id whose visibility to colour");
  common(map);
  map->callback([args, &exit_code] { exit_code = RenderMap(*args); });

  CLI::App* match = render->add_subcommand(
      "match", "Match PRIOR onto USER (as fleetmap match) and draw user, prior and combined map.");
  match->add_option("USER", args->user_path, "user map file")->required();
  match->add_option("PRIOR", args->prior_path, "prior map file")->required();
  match->add_option("--transmitter", args->transmitter,
                    "user transmitter id whose visibility to colour");
  AddMatchingFlags(*match, args->matching);
  common(match);
  match->callback([args, match, &exit_code] { exit_code = RenderMatch(*args, *match); });
}

}  // namespace fleetmap::tools

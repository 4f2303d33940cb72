// fleetmap fleet: a merger and N agents as separate processes on localhost,
// watched over DDS; a summary against the simulator's truth, the merged map
// and its picture (docs/fleet.md).
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <numbers>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "agent/agent_options.h"
#include "core/evaluation/thesis_evaluation.h"
#include "core/io/atomic_file.h"
#include "core/io/install_paths.h"
#include "core/io/map_file.h"
#include "core/io/text_proto.h"
#include "core/scenario/scenario.h"
#include "core/scenario/scenario_geometry.h"
#include "merger/merger_messages.h"
#include "tools/cli_checks.h"
#include "tools/command_line.h"
#include "tools/commands.h"
#include "tools/fleet_observer.h"
#include "tools/process/child_process.h"
#include "tools/render/map_renderer.h"
#include "transport/shutdown.h"
#include "transport/topics.h"

namespace fleetmap::tools {
namespace {

using Clock = std::chrono::steady_clock;

constexpr double kWrongMergeM = 2.0;

struct FleetArgs {
  std::string scenario = DefaultScenarioPath();
  int agents = 0;  // 0: one per track
  double rate = 20.0;
  double publish_period_s = 5.0;
  std::uint64_t seed = 1;
  std::uint32_t domain = 0;
  std::string partition = "fleetmap";
  std::string out_dir = "out/fleet";
  std::string merger_config = (ConfigDir() / "merger.txtpb").string();
  std::string agent_config = (ConfigDir() / "agent.txtpb").string();
  // Installed, the binaries beside this one; in the build tree, its own.
  std::string agent_bin = CompanionBinary("fleetmap-agent", FLEETMAP_AGENT_BIN).string();
  std::string merger_bin = CompanionBinary("fleetmap-merger", FLEETMAP_MERGER_BIN).string();
  double timeout_s = 600.0;
  std::string command_line;  // for summary.json (GivenCommandLine, -o left out)
};

struct AgentRun {
  const ScenarioTrack* track;
  std::string id;
  Rigid2d world_from_map;  // the simulator's truth, for the summary only
  std::filesystem::path log;
  std::optional<ChildProcess> process;
};

// What every agent is told over its config (agent_config): the fleet's
// scenario, track, pace, hexagon, seed and DDS.
AgentOverrides AgentFlags(const FleetArgs& args, const ScenarioTrack& track, double hex_side_m) {
  AgentOverrides o;
  o.scenario = args.scenario;
  o.track = track.id;
  o.rate = args.rate;
  o.publish_period_s = args.publish_period_s;
  o.hex_side_m = hex_side_m;
  o.seed = args.seed;
  o.wait_for_merge_s = 20.0;
  o.domain = args.domain;
  o.partition = args.partition;
  return o;
}

// The agents' config as each of the first num_agents agents will read it
// (one per track in order), so that a bad one fails
// before anything starts. The fleet runs Channel-SLAM agents of the
// scenario's tracks: a gnss block is refused.
Status CheckAgentConfig(const FleetArgs& args, const Scenario& scenario, int num_agents,
                        double hex_side_m) {
  Result<proto::AgentConfig> read = ReadAgentConfigFile(args.agent_config);
  if (!read) return std::unexpected(read.error());
  const proto::AgentConfig& config = *read;
  if (config.has_gnss()) {
    return std::unexpected(fmt::format(
        "{}: gnss: fleetmap fleet runs Channel-SLAM agents on the tracks of {}; a GNSS agent "
        "config cannot be used here",
        args.agent_config, args.scenario));
  }
  for (int i = 0; i < num_agents; ++i) {
    proto::AgentConfig c = config;
    AgentFlags(args, scenario.tracks[i], hex_side_m).ApplyTo(c);
    if (Result<AgentOptions> o = AgentOptionsFromProto(c, args.agent_config); !o) {
      return std::unexpected(o.error());
    }
  }
  return {};
}

std::string Seconds(Clock::time_point since) {
  return fmt::format("{:6.1f} s", std::chrono::duration<double>(Clock::now() - since).count());
}

int RunFleet(const FleetArgs& args) {
  Result<Scenario> scenario = ReadScenarioFile(args.scenario);
  if (!scenario) {
    std::cerr << "fleetmap fleet: " << scenario.error() << "\n";
    return 2;
  }
  const int num_tracks = static_cast<int>(scenario->tracks.size());
  const int n = args.agents == 0 ? num_tracks : args.agents;
  if (n < 1 || n > num_tracks) {
    std::cerr << fmt::format(
        "fleetmap fleet: --agents: value {} is outside [1, {}] (the tracks of {})\n", n, num_tracks,
        args.scenario);
    return 2;
  }
  proto::MergerConfig merger_config;
  if (Status s = ReadTextProtoFile(args.merger_config, merger_config); !s) {
    std::cerr << "fleetmap fleet: " << s.error() << "\n";
    return 2;
  }
  // Validated here too, so that a bad config fails before anything starts;
  // the agents publish the merger's hexagon size.
  const Result<MergerOptions> merger_options =
      MergerOptionsFromProto(merger_config, args.merger_config);
  if (!merger_options) {
    std::cerr << "fleetmap fleet: " << merger_options.error() << "\n";
    return 2;
  }
  const double hex_side_m = merger_options->hex_side_m;
  if (Status s = CheckAgentConfig(args, *scenario, n, hex_side_m); !s) {
    std::cerr << "fleetmap fleet: --agent-config: " << s.error() << "\n";
    return 2;
  }
  const std::filesystem::path out = args.out_dir;
  const std::filesystem::path logs = out / "logs";
  const std::filesystem::path state = out / "merger-state";
  std::error_code ec;
  std::filesystem::remove_all(state, ec);  // the fleet's own scratch state from a previous run
  std::filesystem::create_directories(logs, ec);
  if (ec) {
    std::cerr << "fleetmap fleet: --out " << out.string() << ": " << ec.message() << "\n";
    return 2;
  }
  std::filesystem::remove(logs / "merger.log", ec);

  InstallStopHandlers();
  auto observer = FleetObserver::Open(args.domain, args.partition, "fleetmap fleet");
  if (!observer) {
    std::cerr << "fleetmap fleet: " << observer.error() << "\n";
    return 1;
  }
  const std::string domain = std::to_string(args.domain);
  auto merger =
      ChildProcess::Spawn({args.merger_bin, "--config", args.merger_config, "--domain", domain,
                           "--partition", args.partition, "--state-dir", state.string()},
                          logs / "merger.log");
  if (!merger) {
    std::cerr << "fleetmap fleet: " << merger.error() << "\n";
    return 1;
  }
  ThesisEvaluationOptions eval;
  eval.seed = args.seed;
  std::vector<AgentRun> agents;
  for (int i = 0; i < n; ++i) {
    const ScenarioTrack& track = scenario->tracks[i];
    AgentRun run{&track, fmt::format("agent{:02d}", track.id), {}, {}, {}};
    const Rigid2d world_from_filter(0.0, track.waypoints.front());
    run.world_from_map = world_from_filter * MakeTrackRun(eval, track).stored_from_filter.inverse();
    run.log = logs / (run.id + ".log");
    std::filesystem::remove(run.log, ec);
    std::vector<std::string> argv = {args.agent_bin, "--config", args.agent_config};
    for (std::string& f : AgentFlags(args, track, hex_side_m).Flags()) argv.push_back(std::move(f));
    auto p = ChildProcess::Spawn(argv, run.log);
    if (!p) {
      std::cerr << "fleetmap fleet: " << p.error() << "\n";
      return 1;  // the destructors stop what was started
    }
    run.process = std::move(*p);
    agents.push_back(std::move(run));
  }
  std::string agent_pids;
  for (const AgentRun& a : agents) agent_pids += " " + std::to_string(a.process->pid());
  std::cerr << fmt::format(
      "fleetmap fleet: merger (pid {}) and {} agents (pids{}) on domain {} partition {}; logs in "
      "{}\n",
      merger->pid(), n, agent_pids, args.domain, args.partition, logs.string());

  const Clock::time_point start = Clock::now();
  Clock::time_point last_line = start;
  const bool tty = isatty(STDERR_FILENO) != 0;
  int failed = 0;
  for (;;) {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    if (Status s = (*observer)->Poll(); !s) {
      std::cerr << "fleetmap fleet: " << s.error() << "\n";
      return 1;
    }
    if (StopRequested()) {
      std::cerr << "\nfleetmap fleet: interrupted; stopping every process\n";
      return 130;
    }
    if (merger->Poll()) {
      std::cerr << fmt::format("\nfleetmap fleet: the merger exited early with status {}; see {}\n",
                               *merger->Poll(), (logs / "merger.log").string());
      return 1;
    }
    int done = 0;
    for (AgentRun& a : agents) {
      if (const auto status = a.process->Poll()) {
        ++done;
        if (*status != 0) {
          std::cerr << fmt::format("\nfleetmap fleet: {} exited with status {}; see {}\n", a.id,
                                   *status, a.log.string());
          ++failed;
        }
      }
    }
    if (failed > 0) return 1;
    if (Clock::now() - last_line >= std::chrono::seconds(1) || done == n) {
      last_line = Clock::now();
      double progress = 0.0;
      for (const AgentRun& a : agents) {
        const auto it = (*observer)->agents.find(a.id);
        progress += it == (*observer)->agents.end() ? 0.0 : it->second.progress;
      }
      const auto& merged = (*observer)->merged;
      const std::string line = fmt::format(
          "[{}] agents done {}/{}, mean progress {:3.0f}%, merged map revision {} ({} agents)",
          Seconds(start), done, n, 100.0 * progress / n, merged ? merged->map.revision : 0,
          merged ? merged->agents.size() : 0);
      std::cerr << (tty ? "\r" : "") << line << (tty ? "" : "\n") << std::flush;
    }
    if (done == n) break;
    if (Clock::now() - start > std::chrono::duration<double>(args.timeout_s)) {
      std::cerr << fmt::format("\nfleetmap fleet: --timeout {} s reached; stopping every process\n",
                               args.timeout_s);
      return 1;
    }
  }
  if (tty) std::cerr << "\n";
  // The merger settles on the canonical map once no map has arrived for its
  // settle_after_s; the settled reports and merged map follow.
  const Clock::time_point settle = Clock::now();
  while (!(*observer)->MergedMatchesReports() && Clock::now() - settle < std::chrono::seconds(5)) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    if (Status s = (*observer)->Poll(); !s) {
      std::cerr << "fleetmap fleet: " << s.error() << "\n";
      return 1;
    }
  }
  const int merger_status = merger->Stop();
  if (merger_status != 0) {
    std::cerr << fmt::format("fleetmap fleet: the merger ended with status {}; see {}\n",
                             merger_status, (logs / "merger.log").string());
    return 1;
  }
  const FleetObserver& o = **observer;
  if (!o.merged) {
    std::cerr << "fleetmap fleet: no merged map was received\n";
    return 1;
  }

  // Summary against the truth: the global frame is the anchor's map frame.
  const auto truth_of = [&agents](const std::string& id) -> const AgentRun* {
    for (const AgentRun& a : agents) {
      if (a.id == id) return &a;
    }
    return nullptr;
  };
  const AgentRun* anchor = truth_of(o.merged->anchor_agent_id);
  nlohmann::json summary;
  summary["command"] = args.command_line;
  summary["scenario"] = args.scenario;
  summary["agent_config"] = args.agent_config;
  summary["agent_bin"] = args.agent_bin;
  summary["merger_bin"] = args.merger_bin;
  summary["anchor"] = o.merged->anchor_agent_id;
  summary["merged_revision"] = o.merged->map.revision;
  std::cout << fmt::format("{:<9} {:>17} {:<34} {:>8} {:>8} {:>10} {:>16}\n", "agent", "revision",
                           "verdict", "V_ratio", "N_common", "rot [deg]", "error [m]");
  int merged_count = 0;
  int wrong_count = 0;
  for (const AgentRun& a : agents) {
    const auto it = o.reports.find(a.id);
    nlohmann::json j;
    j["agent"] = a.id;
    j["track"] = a.track->id;
    if (it == o.reports.end()) {
      j["verdict"] = "no report";
      std::cout << fmt::format("{:<9} {:>17} {:<34}\n", a.id, "-", "no report");
      summary["agents"].push_back(j);
      continue;
    }
    const AlignmentReport& r = it->second;
    j["revision"] = r.revision;
    j["verdict"] = std::string(AgentVerdictName(r.verdict));
    j["reason"] = r.reason;
    std::string rot = "-", err = "-", v = "-", nc = "-";
    if ((r.verdict == AgentVerdict::kMerged || r.verdict == AgentVerdict::kAnchor) &&
        anchor != nullptr) {
      ++merged_count;
      const Rigid2d truth = anchor->world_from_map.inverse() * a.world_from_map;
      const double rot_deg = std::abs(NormalizeAngle(r.global_from_agent.angle() - truth.angle())) *
                             180.0 / std::numbers::pi;
      // Mean displacement of the agent's track (its mapped area) between the
      // estimated and the true transform.
      const Rigid2d map_from_world = a.world_from_map.inverse();
      double sum = 0.0;
      for (const Eigen::Vector2d& w : a.track->waypoints) {
        const Eigen::Vector2d p = map_from_world * w;
        sum += (r.global_from_agent * p - truth * p).norm();
      }
      const double error_m = sum / static_cast<double>(a.track->waypoints.size());
      rot = fmt::format("{:.2f}", rot_deg);
      // Wrong as the success criterion of thesis 4.2 counts it: the map is
      // placed more than 2 m from the truth on average over the track.
      const bool wrong = error_m > kWrongMergeM;
      err = fmt::format("{:.2f}{}", error_m, wrong ? " WRONG" : "");
      wrong_count += wrong;
      j["wrong_merge"] = wrong;
      j["rotation_error_deg"] = rot_deg;
      j["map_error_m"] = error_m;
      if (r.verdict == AgentVerdict::kMerged) {
        v = fmt::format("{:.3f}", r.v_ratio);
        nc = std::to_string(r.n_common);
        j["v_ratio"] = r.v_ratio;
        j["n_common"] = r.n_common;
      }
    }
    std::cout << fmt::format("{:<9} {:>17} {:<34} {:>8} {:>8} {:>10} {:>16}\n", a.id, r.revision,
                             AgentVerdictName(r.verdict), v, nc, rot, err);
    summary["agents"].push_back(j);
  }
  summary["agents_merged"] = merged_count;
  summary["wrong_merges"] = wrong_count;
  std::cout << fmt::format(
      "{} of {} agents merged into merged map revision {} ({} transmitters, {} hexagons); anchor "
      "{}; {} wrong merges (placed > {} m from the truth)\n",
      merged_count, n, o.merged->map.revision, o.merged->map.transmitters.size(),
      o.merged->map.visibility.num_cells(), o.merged->anchor_agent_id, wrong_count, kWrongMergeM);

  const auto merged_path = out / "merged.fmap";
  if (Status s = WriteMapFile(o.merged->map, merged_path); !s) {
    std::cerr << "fleetmap fleet: " << s.error() << "\n";
    return 1;
  }
  if (Status s = WriteFileAtomically(out / "summary.json", summary.dump(2) + "\n"); !s) {
    std::cerr << "fleetmap fleet: " << s.error() << "\n";
    return 1;
  }
  // The picture: the merged map moved into the world by the anchor's true
  // pose, over the scenario, so that a wrong merge shows.
  const ScenarioGeometry geometry(*scenario);
  std::optional<HybridMap> in_world;
  if (anchor != nullptr) in_world = TransformHybridMap(o.merged->map, anchor->world_from_map);
  const render::Panel panels[] = {
      {fmt::format("merged map, global frame ({} agents)", merged_count), nullptr, &o.merged->map,
       std::nullopt, false},
      {"merged map placed by the anchor's true pose", &geometry, in_world ? &*in_world : nullptr,
       std::nullopt, true}};
  const auto picture = out / "merged.png";
  if (Status s = render::RenderPanels(panels, picture); !s) {
    std::cerr << "fleetmap fleet: " << s.error() << "\n";
    return 1;
  }
  std::cout << fmt::format("wrote {}, {} and {}\n", merged_path.string(), picture.string(),
                           (out / "summary.json").string());
  return 0;
}

}  // namespace

void RegisterFleetCommand(CLI::App& app, int& exit_code) {
  auto args = std::make_shared<FleetArgs>();
  CLI::App* cmd = app.add_subcommand(
      "fleet",
      "Start a merger and one agent per scenario track as separate processes on localhost, wait "
      "for the agents, print a summary against the simulator's truth, write the merged map and "
      "its picture; every process started is stopped, also on Ctrl-C or failure.");
  cmd->add_option("--scenario", args->scenario, "scenario file")->capture_default_str();
  cmd->add_option("--agents", args->agents, "number of agents, one per track in order (0: all)")
      ->capture_default_str();
  cmd->add_option("--rate", args->rate,
                  "simulated seconds per second of every agent (0: unthrottled)")
      ->capture_default_str();
  cmd->add_option("--publish-period", args->publish_period_s,
                  "simulated seconds between an agent's publications")
      ->capture_default_str();
  cmd->add_option("--seed", args->seed, "simulation seed of every agent")
      ->check(Seed())
      ->capture_default_str();
  cmd->add_option("--domain", args->domain, "DDS domain id")->capture_default_str();
  cmd->add_option("--partition", args->partition, "DDS partition")->capture_default_str();
  cmd->add_option("-o,--out", args->out_dir, "output directory (merged map, picture, logs)")
      ->capture_default_str();
  cmd->add_option("--merger-config", args->merger_config, "config of fleetmap-merger")
      ->capture_default_str();
  cmd->add_option("--agent-config", args->agent_config,
                  "config of every fleetmap-agent (its slam { ... } options; the fleet sets the "
                  "scenario, track, pace, hexagon side, seed and DDS)")
      ->capture_default_str();
  cmd->add_option("--agent-bin", args->agent_bin, "fleetmap-agent binary")->capture_default_str();
  cmd->add_option("--merger-bin", args->merger_bin, "fleetmap-merger binary")
      ->capture_default_str();
  cmd->add_option("--timeout", args->timeout_s, "seconds before everything is stopped")
      ->check(AtLeast(0.0, false, "the fleet needs some time"))
      ->capture_default_str();
  cmd->callback([cmd, args, &exit_code] {
    args->command_line = GivenCommandLine(*cmd, {"--out"});
    exit_code = RunFleet(*args);
  });
}

}  // namespace fleetmap::tools

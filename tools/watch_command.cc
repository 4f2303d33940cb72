// fleetmap watch: follow a running fleet over DDS (agents and a merger of
// one domain and partition, on this host or a LAN) and keep its latest
// merged map on disk.
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <map>
#include <memory>
#include <numbers>
#include <string>
#include <thread>
#include <tuple>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "core/io/atomic_file.h"
#include "core/io/map_file.h"
#include "tools/cli_checks.h"
#include "tools/commands.h"
#include "tools/export/octomap_export.h"
#include "tools/fleet_observer.h"
#include "tools/render/map_renderer.h"
#include "transport/dds_entity.h"
#include "transport/shutdown.h"

namespace fleetmap::tools {
namespace {

using Clock = std::chrono::steady_clock;

struct WatchArgs {
  std::uint32_t domain = 0;
  std::string partition = "fleetmap";
  std::string out_dir;  // empty: print only
  bool once = false;
  bool until_finished = false;
  double timeout_s = 0.0;  // 0: until Ctrl-C
  bool quiet = false;      // no line per report or merged occupancy revision
};

// What a report says that a reader wants to see change.
auto ReportKey(const AlignmentReport& r) {
  return std::tuple(r.revision, r.verdict, r.merged_revision, r.provisional, r.reference_agent_id,
                    r.agent_finished);
}

auto MergedKey(const MergedMapMessage& m) {
  return std::tuple(m.map.revision, m.provisional, m.agents, m.anchor_agent_id);
}

auto OccupancyKey(const MergedOccupancyMessage& m) {
  return std::tuple(m.map.revision, m.agents);
}

std::string OccupancyLine(const MergedOccupancyMessage& m) {
  std::string agents;
  for (const auto& [id, revision] : m.agents) {
    agents += fmt::format("{}{}@{}", agents.empty() ? "" : ", ", id, revision);
  }
  return fmt::format("merged occupancy revision {}: {} agents ({}), {} voxels of {:g} m in {}",
                     m.map.revision, m.agents.size(), agents, m.map.keys.size(), m.map.resolution_m,
                     m.map.frame_id);
}

std::string ReportLine(const AlignmentReport& r) {
  std::string line =
      fmt::format("{} revision {}: {}", r.agent_id, r.revision, AgentVerdictName(r.verdict));
  if (r.verdict == AgentVerdict::kMerged) {
    line += fmt::format(" onto {} (V_ratio {:.3f} over {} hexagons, rotation {:.1f} deg)",
                        r.reference_agent_id, r.v_ratio, r.n_common,
                        r.global_from_agent.angle() * 180.0 / std::numbers::pi);
  }
  if (r.provisional) line += ", provisional";
  if (r.agent_finished) line += ", its last revision";
  if (!r.reason.empty()) line += ": " + r.reason;
  return line;
}

std::string MergedLine(const MergedMapMessage& m) {
  std::string agents;
  for (const auto& [id, revision] : m.agents) {
    agents += fmt::format("{}{}@{}", agents.empty() ? "" : ", ", id, revision);
  }
  return fmt::format(
      "merged map revision {}{}: anchor {}, {} agents ({}), {} transmitters, {} "
      "hexagons",
      m.map.revision, m.provisional ? " (provisional)" : "", m.anchor_agent_id, m.agents.size(),
      agents, m.map.transmitters.size(), m.map.visibility.num_cells());
}

nlohmann::json ReportJson(const AlignmentReport& r) {
  nlohmann::json j;
  j["agent"] = r.agent_id;
  j["revision"] = r.revision;
  j["verdict"] = std::string(AgentVerdictName(r.verdict));
  j["reason"] = r.reason;
  j["provisional"] = r.provisional;
  j["agent_finished"] = r.agent_finished;
  j["merged_revision"] = r.merged_revision;
  if (r.verdict == AgentVerdict::kMerged || r.verdict == AgentVerdict::kAnchor) {
    j["global_from_agent"] = {{"x_m", r.global_from_agent.translation().x()},
                              {"y_m", r.global_from_agent.translation().y()},
                              {"angle_rad", r.global_from_agent.angle()}};
  }
  if (r.verdict == AgentVerdict::kMerged) {
    j["reference"] = r.reference_agent_id;
    j["v_ratio"] = r.v_ratio;
    j["n_common"] = r.n_common;
    j["candidates_tried"] = r.candidates_tried;
  }
  return j;
}

// DIR/merged.fmap, merged_summary.json and merged.png, each written atomically.
Status WriteMerged(const MergedMapMessage& m, const std::filesystem::path& dir) {
  if (Status s = WriteMapFile(m.map, dir / "merged.fmap"); !s) return s;
  nlohmann::json j;
  j["merger"] = m.merger_id;
  j["anchor"] = m.anchor_agent_id;
  j["revision"] = m.map.revision;
  j["provisional"] = m.provisional;
  for (const auto& [id, revision] : m.agents) {
    j["agents"].push_back({{"agent", id}, {"revision", revision}});
  }
  j["transmitters"] = m.map.transmitters.size();
  j["hexagons"] = m.map.visibility.num_cells();
  if (Status s = WriteFileAtomically(dir / "merged_summary.json", j.dump(2) + "\n"); !s) return s;
  const render::Panel panel{fmt::format("merged map revision {}, global frame ({} agents)",
                                        m.map.revision, m.agents.size()),
                            nullptr, &m.map, std::nullopt, false};
  return render::RenderPanels(std::span(&panel, 1), dir / "merged.png");
}

std::string Seconds(Clock::time_point since) {
  return fmt::format("[{:6.1f} s]", std::chrono::duration<double>(Clock::now() - since).count());
}

int RunWatch(const WatchArgs& args) {
  const std::filesystem::path out = args.out_dir;
  if (!out.empty()) {
    std::error_code ec;
    std::filesystem::create_directories(out, ec);
    if (ec) {
      std::cerr << "fleetmap watch: --out " << out.string() << ": " << ec.message() << "\n";
      return 2;
    }
  }
  InstallStopHandlers();
  auto observer = FleetObserver::Open(args.domain, args.partition, "fleetmap watch");
  if (!observer) {
    std::cerr << "fleetmap watch: " << observer.error() << "\n";
    return 1;
  }
  FleetObserver& o = **observer;
  std::cerr << fmt::format("fleetmap watch: domain {} partition {} (CYCLONEDDS_URI={})\n",
                           args.domain, args.partition, dds::UseDefaultDdsConfig());
  const Clock::time_point start = Clock::now();
  std::map<std::string, decltype(ReportKey(AlignmentReport{}))> shown_reports;
  std::optional<decltype(MergedKey(MergedMapMessage{}))> shown_merged;
  std::optional<decltype(OccupancyKey(MergedOccupancyMessage{}))> shown_occupancy;
  std::map<std::string, std::string> shown_states;
  bool received = false;
  const std::string silent = fmt::format(
      "silent (no status for {:g} s)", std::chrono::duration<double>(dds::kStatusLease).count());
  const auto show_state = [&](const std::string& id, const std::string& state) {
    std::string& shown = shown_states[id];
    if (shown == state) return;
    shown = state;
    std::cout << Seconds(start) << " " << id << " " << state << "\n";
  };
  for (;;) {
    if (Status s = o.Poll(); !s) {
      std::cerr << "fleetmap watch: " << s.error() << "\n";
      return 1;
    }
    // An agent that fell silent while this loop was busy, and is heard
    // again: its silence first, then its state below.
    for (const std::string& id : o.fell_silent) {
      if (o.agents.contains(id) && !o.Finished(id)) show_state(id, silent);
    }
    for (const std::string& id : o.AgentIds()) {
      // A finished agent that exits falls silent too: it stays "finished".
      // One known from a report only (its status never came) gets a line
      // when the report relays that it finished: "running" and "silent"
      // speak of its status.
      if (!o.agents.contains(id) && !o.Finished(id)) continue;
      show_state(id, o.Finished(id) ? "finished" : !o.heartbeats.alive(id) ? silent : "running");
    }
    bool reports_changed = false;
    for (const auto& [id, r] : o.reports) {
      auto it = shown_reports.find(id);
      if (it != shown_reports.end() && it->second == ReportKey(r)) continue;
      shown_reports[id] = ReportKey(r);
      reports_changed = true;
      if (!args.quiet) std::cout << Seconds(start) << " " << ReportLine(r) << "\n";
    }
    if (o.merged && (!shown_merged || *shown_merged != MergedKey(*o.merged))) {
      shown_merged = MergedKey(*o.merged);
      received = true;
      std::cout << Seconds(start) << " " << MergedLine(*o.merged) << "\n";
      if (!out.empty()) {
        if (Status s = WriteMerged(*o.merged, out); !s) {
          std::cerr << "fleetmap watch: " << s.error() << "\n";
          return 1;
        }
      }
    }
    if (o.occupancy && (!shown_occupancy || *shown_occupancy != OccupancyKey(*o.occupancy))) {
      shown_occupancy = OccupancyKey(*o.occupancy);
      received = true;
      if (!args.quiet) std::cout << Seconds(start) << " " << OccupancyLine(*o.occupancy) << "\n";
      if (!out.empty() && !o.occupancy->map.keys.empty()) {
        if (Status s = exporting::WriteOctomap(o.occupancy->map, out / "merged_occupancy.bt"); !s) {
          std::cerr << "fleetmap watch: " << s.error() << "\n";
          return 1;
        }
      }
    }
    if (reports_changed && !out.empty()) {
      nlohmann::json j = nlohmann::json::array();
      for (const auto& [id, r] : o.reports) j.push_back(ReportJson(r));
      if (Status s = WriteFileAtomically(out / "reports.json", j.dump(2) + "\n"); !s) {
        std::cerr << "fleetmap watch: " << s.error() << "\n";
        return 1;
      }
    }
    std::cout << std::flush;
    // Settled: the merged map with every report, and the merged occupancy
    // with the last revision of every agent the merger does not report on
    // (GNSS agents); a fleet may mix both.
    if ((args.once || args.until_finished) && o.Settled() &&
        (!args.until_finished || o.AgentsFinished())) {
      return 0;
    }
    if (StopRequested()) {
      if (received) return 0;
      std::cerr << fmt::format("fleetmap watch: interrupted; no merged map on domain {} partition {}\n",
                               args.domain, args.partition);
      return 1;
    }
    if (args.timeout_s > 0.0 &&
        Clock::now() - start > std::chrono::duration<double>(args.timeout_s)) {
      const bool waiting = args.once || args.until_finished;
      if (received && !waiting) return 0;
      std::cerr << fmt::format(
          "fleetmap watch: {} on domain {} partition {} within {} s\n",
          !received             ? "no merged map"
          : args.until_finished ? "the agents heard of did not all finish with a settled merged map"
                                : "no settled merged map",
          args.domain, args.partition, args.timeout_s);
      return 1;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
}

}  // namespace

void RegisterWatchCommand(CLI::App& app, int& exit_code) {
  auto args = std::make_shared<WatchArgs>();
  CLI::App* cmd = app.add_subcommand(
      "watch",
      "Follow a running fleet over DDS (its merger and agents on one domain and partition): print "
      "every alignment report and merged map revision as it arrives; with -o DIR keep the latest "
      "merged map (merged.fmap, merged_summary.json, merged.png) and reports (reports.json) "
      "there, and of GNSS agents the merged occupancy (merged_occupancy.bt, OctoMap).");
  cmd->add_option("--domain", args->domain, "DDS domain id")->capture_default_str();
  cmd->add_option("--partition", args->partition, "DDS partition")->capture_default_str();
  cmd->add_option("-o,--out", args->out_dir,
                  "directory for merged.fmap, merged_summary.json, merged.png, reports.json and "
                  "merged_occupancy.bt, each "
                  "rewritten atomically when it changes");
  cmd->add_flag("--once", args->once,
                "end (status 0) at the first settled merged map that every report agrees with");
  cmd->add_flag("--until-finished", args->until_finished,
                "end (status 0) once every agent heard of has finished and the merged map is "
                "settled and agrees with every report");
  cmd->add_flag("--quiet", args->quiet,
                "print only agents appearing, finishing, falling silent or coming back and each "
                "merged map revision, not every report and merged occupancy revision (for big "
                "fleets; the files of -o are kept as without it)");
  cmd->add_option("--timeout", args->timeout_s,
                  "end after this many seconds: status 0 if a merged map came (with --once or "
                  "--until-finished: what they wait for), else 1; 0: until Ctrl-C")
      ->check(AtLeast(0.0, true, "0 waits until Ctrl-C"))
      ->capture_default_str();
  cmd->callback([args, &exit_code] { exit_code = RunWatch(*args); });
}

}  // namespace fleetmap::tools

// fleetmap-agent: runs the simulated Channel-SLAM of one scenario track in its
// own frame and publishes its cumulative hybrid map on DDS every
// publish_period_s simulated seconds and at the end, each with a higher
// revision; listens to the merged map and reports how well its own map
// agrees with it (docs/agent.md).
#include <algorithm>
#include <chrono>
#include <fstream>
#include <functional>
#include <iostream>
#include <optional>
#include <string>
#include <thread>

#include <CLI/CLI.hpp>
#include <fmt/format.h>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include "agent/agent_options.h"
#include "core/common/malloc_tuning.h"
#include "core/evaluation/thesis_evaluation.h"
#include "core/gnss/nmea.h"
#include "core/io/install_paths.h"
#include "core/io/text_proto.h"
#include "core/matching/matching_options.h"
#include "core/occupancy/gnss_mapper.h"
#include "core/occupancy/gnss_scene.h"
#include "core/occupancy/joint_occupancy.h"
#include "core/occupancy/sparse_occupancy.h"
#include "core/scenario/scenario.h"
#include "core/scenario/scenario_geometry.h"
#include "core/slam/channel_slam.h"
#include "core/visibility/visibility_metric.h"
#include "merger/merger_messages.h"
#include "tools/cli_checks.h"
#include "transport/shutdown.h"
#include "transport/topics.h"

namespace fleetmap {
namespace {

using Clock = std::chrono::steady_clock;

std::int64_t NowUnixNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

class Agent {
 public:
  explicit Agent(AgentOptions options) : options_(std::move(options)) {}

  Status Open() {
    auto node = dds::Node::Open(options_.dds.domain_id, options_.dds.partition);
    if (!node) return std::unexpected(node.error());
    node_ = std::move(*node);
    for (Status s :
         {node_->endpoints.Open(map_writer_), node_->endpoints.Open(status_writer_),
          node_->endpoints.Open(merged_reader_), node_->endpoints.Open(report_reader_),
          node_->endpoints.Open(occupancy_writer_), node_->endpoints.Open(readings_writer_),
          node_->endpoints.Open(merged_occupancy_reader_)}) {
      if (!s) return s;
    }
    return {};
  }

  Status Run() {
    if (options_.gnss) return RunGnss();
    Result<Scenario> scenario = ReadScenarioFile(options_.scenario);
    if (!scenario) return std::unexpected(scenario.error());
    const ScenarioTrack* track = scenario->FindTrack(options_.track);
    if (track == nullptr) {
      return std::unexpected(
          fmt::format("{}: track: no track with id {}", options_.scenario, options_.track));
    }
    const ScenarioGeometry geometry(*scenario);
    ThesisEvaluationOptions eval;
    eval.seed = options_.seed;
    eval.slam = options_.slam;
    eval.slam.hex_sides_m = {options_.hex_side_m};
    const TrackRun track_run = MakeTrackRun(eval, *track);
    const SimulatedRun run = SimulateTrack(geometry, *track, track_run.simulation);
    ChannelSlam slam(track_run.slam);
    stored_from_filter_ = track_run.stored_from_filter;
    particle_grid_m_ = eval.particle_grid_m;
    const double duration_s = run.measurements.empty() ? 0.0 : run.measurements.back().time_s;
    spdlog::info("{}: track {} \"{}\", {:.1f} m, {:.1f} s simulated at rate {}", options_.agent_id,
                 track->id, track->name, track->LengthM(), duration_s, options_.rate);
    const ChannelSlamOptions& so = track_run.slam;
    spdlog::info(
        "{}: Channel-SLAM: {} user particles, {} particles per new transmitter{}, regularization "
        "{}, counting before the first sighting {}{}",
        options_.agent_id, so.user_particles, so.transmitter_particles,
        so.transmitter_particles_per_m > 0.0
            ? fmt::format(" ({} per metre of TOA, at most {})", so.transmitter_particles_per_m,
                          so.max_transmitter_particles)
            : "",
        so.regularization, so.count_before_first_sighting ? "on" : "off",
        so.nonnegative_clock_offset ? ", clock offsets kept nonnegative" : "");

    // Revisions continue across restarts of an agent: they start above the
    // wall-clock time in milliseconds (times 1000), so that a merger that
    // holds an earlier run's revisions takes the new ones (docs/agent.md).
    revision_ = static_cast<std::uint64_t>(NowUnixNs() / 1'000'000) * 1000;
    bool stopped = false;
    if (Status s = Replay(
            run.measurements.size(), [&](std::size_t i) { return run.measurements[i].time_s; },
            duration_s, [&](std::size_t i) { slam.Process(run.measurements[i]); },
            [&] { return Publish(slam); }, [&] { return Service(); }, stopped);
        !s || stopped) {
      return s;
    }
    // Wait for the merger's settled verdict on the last revision (a
    // provisional one, from its fast path, if that is all there is by then).
    const Clock::time_point deadline =
        Clock::now() + std::chrono::duration_cast<Clock::duration>(
                           std::chrono::duration<double>(options_.wait_for_merge_s));
    while (!StopRequested() && Clock::now() < deadline &&
           !(report_ && report_->revision == revision_ && !report_->provisional)) {
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
      if (Status s = Service(); !s) return s;
    }
    if (report_ && report_->revision == revision_) {
      spdlog::info("{}: revision {} {}{}: {}", options_.agent_id, revision_,
                   AgentVerdictName(report_->verdict), report_->provisional ? " (provisional)" : "",
                   report_->reason);
    } else {
      spdlog::warn("{}: no alignment report for revision {} within {} s", options_.agent_id,
                   revision_, options_.wait_for_merge_s);
    }
    if (Status s = SendStatus(fleetmap_dds_kAgentFinished); !s) return s;
    // Let reliable readers acknowledge before the writers go away.
    (void)map_writer_.WaitForAcks(std::chrono::seconds(2));
    (void)status_writer_.WaitForAcks(std::chrono::seconds(1));
    return {};
  }

 private:
  // GNSS mode (docs/gnss.md): the incremental log-odds map (claim 8) of one
  // receiver's log, simulated or real, paced by the epochs' times, published
  // every publish_period_s and at the end on fleetmap/occupancy_map; then the
  // merged occupancy is awaited until it holds the last revision.
  Status RunGnss() {
    const GnssAgentOptions& g = *options_.gnss;
    std::vector<gnss::GnssEpoch> epochs;
    std::optional<occupancy::EnuOrigin> origin;
    if (g.origin) origin = occupancy::EnuOrigin{(*g.origin)[0], (*g.origin)[1], (*g.origin)[2]};
    double ground_m = 0.0;  // ENU height of the ground
    if (!g.scene.empty()) {
      Result<occupancy::GnssScene> scene = occupancy::ReadGnssSceneFile(g.scene);
      if (!scene) return std::unexpected(scene.error());
      for (occupancy::SimulatedLog& log : occupancy::SimulateGnss(*scene)) {
        if (log.receiver_id == g.receiver) epochs = std::move(log.epochs);
      }
      if (epochs.empty()) {
        return std::unexpected(
            fmt::format("{}: gnss.receiver: no receiver with id \"{}\"", g.scene, g.receiver));
      }
      if (!origin) {
        origin = occupancy::EnuOrigin{scene->origin_latitude_deg, scene->origin_longitude_deg,
                                      scene->origin_height_m};
      }
    } else {
      std::ifstream in(g.log);
      if (!in) return std::unexpected(g.log + ": cannot open");
      gnss::NmeaDecoder decoder;
      std::string line;
      while (std::getline(in, line)) decoder.AddLine(line);
      decoder.Finish();
      epochs = decoder.TakeEpochs();
    }
    occupancy::GnssMapperOptions mapper;
    const auto first = std::find_if(epochs.begin(), epochs.end(), [&](const gnss::GnssEpoch& e) {
      return e.fix && e.UnixTime() && FixCovariance(e, mapper.covariance);
    });
    if (first == epochs.end()) return std::unexpected("gnss: no epoch with a fix and a time");
    if (!origin) {
      origin = occupancy::EnuOrigin{first->fix->latitude_deg, first->fix->longitude_deg,
                                    first->fix->altitude_ellipsoid_m.value_or(0.0)};
      ground_m = -mapper.antenna_height_m;
    }
    const occupancy::PreparedLog prepared = occupancy::PrepareLog(
        epochs, *origin, mapper.readings, mapper.covariance, /*require_time=*/true);
    const std::vector<gnss::GnssEpoch>& usable = prepared.usable;
    const std::vector<Eigen::Vector3d>& fixes = prepared.fixes;
    const std::vector<occupancy::SnrReading>& readings = prepared.readings;
    const occupancy::VoxelGrid grid =
        occupancy::LatticeGridAroundFixes(fixes, ground_m, g.cell_m, g.map_height_m);
    occupancy::LogOddsMap map(grid, {g.prior_occupied, mapper.log_odds.clamp_log_odds});
    const std::string frame =
        occupancy::EnuFrameId(origin->latitude_deg, origin->longitude_deg, origin->height_m);
    const double t0 = *usable.front().UnixTime();
    const double duration_s = *usable.back().UnixTime() - t0;
    spdlog::info(
        "{}: GNSS, {} epochs over {:.0f} s, {} readings, frame {}, grid {} x {} x {} of "
        "{} m, rate {}",
        options_.agent_id, usable.size(), duration_s, readings.size(), frame, grid.nx(), grid.ny(),
        grid.nz(), grid.cell_m(), options_.rate);
    revision_ = static_cast<std::uint64_t>(NowUnixNs() / 1'000'000) * 1000;
    std::size_t epochs_done = 0;  // usable epochs replayed
    const auto publish = [&]() -> Status {
      occupancy::SparseOccupancyMap sparse = occupancy::ToSparse(map, grid, g.prior_occupied);
      sparse.agent_id = options_.agent_id;
      sparse.frame_id = frame;
      sparse.revision = ++revision_;
      if (g.publish_readings) {
        // The readings of the epochs replayed so far, with the map's revision.
        occupancy::GnssReadingsBatch batch =
            occupancy::ReadingsBatch(prepared, epochs_done, mapper.covariance);
        batch.agent_id = options_.agent_id;
        batch.frame_id = frame;
        batch.revision = sparse.revision;
        const dds::IdlGnssReadings readings_sample(batch);
        if (Status s = readings_writer_.Write(readings_sample.sample()); !s) return s;
      }
      const dds::IdlOccupancyMap sample(sparse);
      if (Status s = occupancy_writer_.Write(sample.sample()); !s) return s;
      spdlog::info("{}: published occupancy revision {} ({} voxels) at {:.0f}%", options_.agent_id,
                   revision_, sparse.keys.size(), 100.0 * progress_);
      return SendStatus(fleetmap_dds_kAgentRunning);
    };
    std::size_t r = 0;
    bool stopped = false;
    if (Status s = Replay(
            usable.size(), [&](std::size_t t) { return *usable[t].UnixTime() - t0; }, duration_s,
            [&](std::size_t t) {
              epochs_done = t + 1;
              for (; r < readings.size() && readings[r].epoch == t; ++r) {
                map.AddReading(fixes[t], readings[r].elevation_deg, readings[r].azimuth_deg,
                               readings[r].f_los, readings[r].f_nlos);
              }
            },
            publish, [&] { return ServiceStatus(); }, stopped);
        !s || stopped) {
      return s;
    }
    const Clock::time_point deadline =
        Clock::now() + std::chrono::duration_cast<Clock::duration>(
                           std::chrono::duration<double>(options_.wait_for_merge_s));
    bool fused = false;
    while (!fused && !StopRequested() && Clock::now() < deadline) {
      auto taken = merged_occupancy_reader_.Take(
          [&](const fleetmap_dds_MergedOccupancy& m, const dds::SampleMeta& meta) {
            if (!meta.valid_data) return;
            for (std::uint32_t i = 0; i < m.agent_ids._length; ++i) {
              fused = fused || (dds::IdlString(m.agent_ids._buffer[i]) == options_.agent_id &&
                                m.agent_revisions._buffer[i] == revision_);
              if (fused && dds::IdlString(m.agent_ids._buffer[i]) == options_.agent_id) {
                spdlog::info(
                    "{}: revision {} fused into merged occupancy revision {} ({} agents, "
                    "{} voxels)",
                    options_.agent_id, revision_, m.occupancy.revision, m.agent_ids._length,
                    m.occupancy.ix._length);
              }
            }
          });
      if (!taken) return std::unexpected(taken.error());
      if (!fused) std::this_thread::sleep_for(std::chrono::milliseconds(50));
      if (Status s = ServiceStatus(); !s) return s;
    }
    if (!fused) {
      spdlog::warn("{}: revision {} not in a merged occupancy map within {} s", options_.agent_id,
                   revision_, options_.wait_for_merge_s);
    }
    if (Status s = SendStatus(fleetmap_dds_kAgentFinished); !s) return s;
    (void)occupancy_writer_.WaitForAcks(std::chrono::seconds(2));
    if (g.publish_readings) (void)readings_writer_.WaitForAcks(std::chrono::seconds(2));
    (void)status_writer_.WaitForAcks(std::chrono::seconds(1));
    return {};
  }

  // Replays n steps at options_.rate times their pace (0: unthrottled):
  // process(i) at time_of(i) seconds of the run (of end_s), publish() every
  // publish_period_s and after the last step, service() after every step.
  // On a signal it reports the agent finished and sets stopped.
  Status Replay(std::size_t n, const std::function<double(std::size_t)>& time_of, double end_s,
                const std::function<void(std::size_t)>& process,
                const std::function<Status()>& publish, const std::function<Status()>& service,
                bool& stopped) {
    const Clock::time_point start = Clock::now();
    double next_publish_s = options_.publish_period_s;
    for (std::size_t i = 0; i < n && !StopRequested(); ++i) {
      const double time_s = time_of(i);
      if (options_.rate > 0.0) {
        std::this_thread::sleep_until(start +
                                      std::chrono::duration_cast<Clock::duration>(
                                          std::chrono::duration<double>(time_s / options_.rate)));
      }
      process(i);
      progress_ = end_s > 0.0 ? time_s / end_s : 1.0;
      if (time_s >= next_publish_s && i + 1 < n) {
        if (Status s = publish(); !s) return s;
        next_publish_s += options_.publish_period_s;
      }
      if (Status s = service(); !s) return s;
    }
    if (StopRequested()) {
      stopped = true;
      spdlog::info("{}: stopping on signal {}", options_.agent_id, StopSignal());
      return SendStatus(fleetmap_dds_kAgentFinished);
    }
    progress_ = 1.0;
    return publish();
  }

  Status ServiceStatus() {
    if (Clock::now() - last_status_ >= dds::kStatusPeriod)
      return SendStatus(fleetmap_dds_kAgentRunning);
    return {};
  }

  Status Publish(const ChannelSlam& slam) {
    std::vector<HybridMap> maps = slam.Maps(options_.agent_id, particle_grid_m_);
    HybridMap map = TransformHybridMap(maps.front(), stored_from_filter_);
    map.agent_id = options_.agent_id;
    map.frame_id = options_.agent_id + "/map";
    map.revision = ++revision_;
    map.creation_time_unix_ns = NowUnixNs();
    const dds::IdlAgentMap sample(map);
    if (Status s = map_writer_.Write(sample.sample()); !s) return s;
    spdlog::info("{}: published revision {} ({} transmitters, {} hexagons) at {:.0f}%",
                 options_.agent_id, revision_, map.transmitters.size(), map.visibility.num_cells(),
                 100.0 * progress_);
    own_map_ = std::move(map);
    return SendStatus(fleetmap_dds_kAgentRunning);
  }

  // Heartbeat, merged map and reports; cheap when there is nothing new.
  Status Service() {
    if (Clock::now() - last_status_ >= dds::kStatusPeriod) {
      if (Status s = SendStatus(fleetmap_dds_kAgentRunning); !s) return s;
    }
    bool fresh = false;
    auto reports = report_reader_.Take(
        [this, &fresh](const fleetmap_dds_AlignmentReport& s, const dds::SampleMeta& meta) {
          if (!meta.valid_data || dds::IdlString(s.agent_id) != options_.agent_id) return;
          report_ = ReportFromIdl(s);
          fresh = true;
        });
    if (!reports) return std::unexpected(reports.error());
    auto merged = merged_reader_.Take(
        [this, &fresh](const fleetmap_dds_MergedMap& s, const dds::SampleMeta& meta) {
          if (!meta.valid_data) return;
          Result<MergedMapMessage> m = MergedMapFromIdl(s);
          if (!m) {
            spdlog::warn("{}: merged map rejected: {}", options_.agent_id, m.error());
            return;
          }
          merged_ = std::move(m->map);
          fresh = true;
        });
    if (!merged) return std::unexpected(merged.error());
    if (fresh) UpdateAgreement();
    return {};
  }

  // V_ratio (eq. 3.11) of the own map, moved by the merger's transform, against
  // the merged map, over the transmitters the merger associated (default H_threshold).
  void UpdateAgreement() {
    if (!report_ || !merged_ || !own_map_ || report_->merged_revision != own_map_->revision) {
      return;
    }
    if (report_->verdict != AgentVerdict::kMerged && report_->verdict != AgentVerdict::kAnchor) {
      return;
    }
    std::vector<Association> merged_to_own;
    for (const Association& a : report_->associations)
      merged_to_own.push_back({a.prior_id, a.user_id});
    const VisibilityMap own_in_global =
        TransformVisibilityMap(own_map_->visibility, report_->global_from_agent);
    const VisibilityMismatch m = ComputeVisibilityMismatch(
        merged_->visibility, own_in_global, merged_to_own, MatchingOptions{}.h_threshold);
    v_ratio_ = m.v_ratio().value_or(-1.0);
    spdlog::info("{}: agreement with merged map revision {}: V_ratio {:.3f} over {} hexagons",
                 options_.agent_id, merged_->revision, v_ratio_, m.n_common);
  }

  Status SendStatus(std::uint32_t state) {
    fleetmap_dds_AgentStatus s{};
    s.agent_id = options_.agent_id.data();
    s.state = state;
    s.revision = revision_;
    s.progress = progress_;
    s.v_ratio_with_merged = v_ratio_;
    last_status_ = Clock::now();
    return status_writer_.Write(s);
  }

  AgentOptions options_;
  Rigid2d stored_from_filter_;
  double particle_grid_m_ = 0.1;
  std::uint64_t revision_ = 0;
  double progress_ = 0.0;
  double v_ratio_ = -1.0;
  Clock::time_point last_status_{};
  std::optional<HybridMap> own_map_;
  std::optional<HybridMap> merged_;
  std::optional<AlignmentReport> report_;
  std::unique_ptr<dds::Node> node_;
  dds::Writer<fleetmap_dds_AgentMap> map_writer_;
  dds::Writer<fleetmap_dds_AgentStatus> status_writer_;
  dds::Reader<fleetmap_dds_MergedMap> merged_reader_;
  dds::Reader<fleetmap_dds_AlignmentReport> report_reader_;
  dds::Writer<fleetmap_dds_OccupancyMap> occupancy_writer_;
  dds::Writer<fleetmap_dds_GnssReadings> readings_writer_;
  dds::Reader<fleetmap_dds_MergedOccupancy> merged_occupancy_reader_;
};

int Main(int argc, char** argv) {
  (void)KeepLargeBlocksInHeap();  // maps of megabytes encoded per publication
  std::string config_path = (ConfigDir() / "agent.txtpb").string();
  AgentOverrides o;
  std::string log_level = "info";
  CLI::App app(
      "fleetmap-agent: Channel-SLAM of one scenario track, its map published on DDS "
      "(docs/agent.md).");
  app.set_version_flag("--version", VersionText("fleetmap-agent"));
  app.add_option("-c,--config", config_path, "agent config (proto AgentConfig, text format)")
      ->capture_default_str();
  app.add_option("--scenario", o.scenario, "scenario file (overrides scenario)");
  app.add_option("--track", o.track, "track id (overrides track)");
  app.add_option("--agent-id", o.agent_id, "agent id, the DDS key (default agentNN)");
  app.add_option("--rate", o.rate, "simulated seconds per second; 0: as fast as possible");
  app.add_option("--publish-period", o.publish_period_s, "simulated seconds between publications");
  app.add_option("--hex-side", o.hex_side_m, "hexagon side of the published map, metres");
  app.add_option("--seed", o.seed, "simulation and filter seed")->check(tools::Seed());
  app.add_option("--wait-for-merge", o.wait_for_merge_s,
                 "seconds to wait for the last revision's report");
  app.add_option("--gnss-scene", o.gnss_scene, "GNSS mode: a simulated scene (config/gnss/)");
  app.add_option("--gnss-receiver", o.gnss_receiver, "GNSS mode: the scene's receiver id");
  app.add_option("--gnss-log", o.gnss_log, "GNSS mode: a real NMEA 0183 log");
  app.add_flag("--gnss-publish-readings", o.gnss_publish_readings,
               "GNSS mode: also publish the fixes and SNR readings (fleetmap/gnss_readings), for a "
               "merger in joint loopy BP mode");
  app.add_option("--domain", o.domain, "DDS domain id");
  app.add_option("--partition", o.partition, "DDS partition");
  app.add_option("--log-level", log_level, "trace, debug, info, warn, error")
      ->check(CLI::IsMember({"trace", "debug", "info", "warn", "error"}))
      ->capture_default_str();
  CLI11_PARSE(app, argc, argv);
  spdlog::set_default_logger(spdlog::stderr_color_st("agent"));
  spdlog::set_level(spdlog::level::from_str(log_level));

  Result<proto::AgentConfig> read = ReadAgentConfigFile(config_path);
  if (!read) {
    std::cerr << "fleetmap-agent: " << read.error() << "\n";
    return 2;
  }
  proto::AgentConfig config = *std::move(read);
  o.ApplyTo(config);
  Result<AgentOptions> options = AgentOptionsFromProto(config, config_path);
  if (!options) {
    std::cerr << "fleetmap-agent: " << options.error() << "\n";
    return 2;
  }
  InstallStopHandlers();
  Agent agent(*options);
  if (Status s = agent.Open(); !s) {
    std::cerr << "fleetmap-agent: " << s.error() << "\n";
    return 1;
  }
  if (Status s = agent.Run(); !s) {
    std::cerr << "fleetmap-agent: " << s.error() << "\n";
    return 1;
  }
  return 0;
}

}  // namespace
}  // namespace fleetmap

int main(int argc, char** argv) { return fleetmap::Main(argc, argv); }

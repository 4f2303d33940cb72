// fleetmap-merger: subscribes to every agent's map, aligns and fuses them
// (merger/fleet_merger.h), publishes the merged map and one alignment report
// per agent revision, and keeps its state in --state-dir (docs/merger.md).
#include <chrono>
#include <filesystem>
#include <iostream>
#include <map>
#include <optional>
#include <set>
#include <string>

#include <CLI/CLI.hpp>
#include <fmt/format.h>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include "core/common/malloc_tuning.h"
#include "core/io/atomic_file.h"
#include "core/io/install_paths.h"
#include "core/io/text_proto.h"
#include "merger/fleet_merger.h"
#include "merger/joint_occupancy_worker.h"
#include "merger/map_decoder.h"
#include "merger/merger_messages.h"
#include "merger/occupancy_fusion.h"
#include "transport/dds_options.h"
#include "transport/heartbeat_monitor.h"
#include "transport/shutdown.h"
#include "transport/topics.h"

namespace fleetmap {
namespace {

constexpr char kStateFile[] = "merger_state.pb";

struct Args {
  std::string config = (ConfigDir() / "merger.txtpb").string();
  std::optional<std::string> state_dir;
  std::optional<std::uint32_t> domain;
  std::optional<std::string> partition;
  std::optional<std::string> anchor;
  std::optional<std::string> merger_id;
  std::string log_level = "info";
};

class MergerService {
 public:
  MergerService(FleetMerger merger, OccupancyFusion occupancy, MergerOptions options,
                std::optional<std::filesystem::path> state,
                std::map<std::string, std::uint64_t> finished)
      : merger_(std::move(merger)),
        options_(std::move(options)),
        state_path_(std::move(state)),
        finished_(std::move(finished)),
        occupancy_fusion_(std::move(occupancy)) {}

  Status Open(const dds::DdsOptions& dds_options) {
    auto node = dds::Node::Open(dds_options.domain_id, dds_options.partition);
    if (!node) return std::unexpected(node.error());
    node_ = std::move(*node);
    for (Status s : {node_->endpoints.Open(maps_), node_->endpoints.Open(status_),
                     node_->endpoints.Open(merged_writer_), node_->endpoints.Open(report_writer_),
                     node_->endpoints.Open(occupancy_), node_->endpoints.Open(readings_),
                     node_->endpoints.Open(merged_occupancy_writer_)}) {
      if (!s) return s;
    }
    auto deadlines = dds::DeadlineMisses::Create(status_.get());
    if (!deadlines) return std::unexpected(deadlines.error());
    status_deadlines_ = std::move(*deadlines);
    auto waitset = dds::WaitSet::Create(node_->participant);
    if (!waitset) return std::unexpected(waitset.error());
    waitset_ = std::move(*waitset);
    if (Status s = waitset_.Attach(status_.condition()); !s) return s;
    if (Status s = waitset_.Attach(occupancy_.condition()); !s) return s;
    if (Status s = waitset_.Attach(readings_.condition()); !s) return s;
    if (joint_mode()) {
      // Its runs end by waking the loop, which publishes their maps.
      joint_ = std::make_unique<JointOccupancyWorker>(options_.merger_id, options_.joint_occupancy,
                                                      [this] { waitset_.Wake(); });
    }
    // The agents' maps are taken and decoded on a thread of their own, which
    // wakes this loop when it has left some in pending_.
    auto decoder = AgentMapDecoder::Start(node_->participant, maps_, options_, pending_,
                                          [this] { waitset_.Wake(); });
    if (!decoder) return std::unexpected(decoder.error());
    decoder_ = std::move(*decoder);
    return {};
  }

  Status Run() {
    // A restored merged map is published at once, and every agent's report.
    if (!merger_.reports().empty()) {
      std::vector<AlignmentReport> reports;
      for (const auto& [id, report] : merger_.reports()) reports.push_back(report);
      if (Status s = Publish(reports, /*merged_changed=*/true); !s) return s;
    }
    if (!joint_mode() && !occupancy_fusion_.agents().empty()) {
      if (Status s = PublishOccupancy(); !s) return s;
    }
    auto last_snapshot = std::chrono::steady_clock::now();
    auto last_map = last_snapshot;
    // Woken at least this often to settle and snapshot.
    const auto tick = std::chrono::milliseconds(
        std::clamp(static_cast<int>(options_.settle_after_s * 1000.0 / 4.0), 10, 100));
    while (!StopRequested()) {
      auto woke = waitset_.Wait(tick);
      if (!woke) return std::unexpected(woke.error());
      waitset_.ClearWake();  // before taking the joint outcome: no wake is lost
      if (Status s = TakeStatus(); !s) return s;
      if (Status s = TakeOccupancy(); !s) return s;
      if (Status s = TakeReadings(); !s) return s;
      if (Status s = PublishJointOutcome(); !s) return s;
      if (std::optional<std::string> error = decoder_->error()) return std::unexpected(*error);
      // Every map decoded since the last round (one per agent, its newest)
      // and every sample refused meanwhile.
      PendingMaps::Batch pending = pending_.Take();
      std::vector<PreparedAgentMap> batch = std::move(pending.maps);
      std::vector<AlignmentReport> reports;
      for (const PendingMaps::Refused& r : pending.refused) {
        spdlog::warn("agent {} revision {}: rejected: {}", r.agent_id, r.revision, r.reason);
        reports.push_back(merger_.Invalid(r.agent_id, r.revision, r.reason));
      }
      const auto now = std::chrono::steady_clock::now();
      const std::size_t batch_size = batch.size();
      const std::uint64_t before = merger_.merged_revision();
      if (batch.empty() && reports.empty()) {
        // Quiet: the canonical merged map replaces a provisional one.
        if (!merger_.provisional() ||
            now - last_map < std::chrono::duration<double>(options_.settle_after_s)) {
          if (Status s = MaybeSnapshot(last_snapshot, false); !s) return s;
          continue;
        }
        reports = merger_.Settle();
        spdlog::debug("settled: {} reports changed", reports.size());
      } else {
        last_map = now;
        std::vector<AlignmentReport> decided = merger_.Submit(
            std::move(batch),
            options_.settle_after_s > 0.0 ? SubmitMode::kFast : SubmitMode::kCanonical,
            SubmitInput::kDecoded);
        dirty_ = dirty_ || !decided.empty();
        reports.insert(reports.end(), decided.begin(), decided.end());
      }
      for (const AlignmentReport& r : reports) {
        spdlog::info("agent {} revision {}: {} (merged revision {}){}", r.agent_id, r.revision,
                     AgentVerdictName(r.verdict), r.merged_revision,
                     r.verdict == AgentVerdict::kMerged || r.verdict == AgentVerdict::kAnchor
                         ? ""
                         : ": " + r.reason);
      }
      const bool changed = merger_.merged_revision() != before;
      const auto merged_at = std::chrono::steady_clock::now();
      if (Status s = Publish(reports, changed); !s) return s;
      const auto ms = [](auto d) { return std::chrono::duration<double, std::milli>(d).count(); };
      spdlog::debug(
          "{} maps ({} overtaken while pending): merged in {:.1f} ms, published in {:.1f} ms",
          batch_size, pending.overtaken, ms(merged_at - now),
          ms(std::chrono::steady_clock::now() - merged_at));
      if (Status s = MaybeSnapshot(last_snapshot, false); !s) return s;
    }
    spdlog::info("stopping on signal {}", StopSignal());
    return MaybeSnapshot(last_snapshot, true);
  }

 private:
  Status Publish(const std::vector<AlignmentReport>& reports, bool merged_changed) {
    for (AlignmentReport r : reports) {
      const auto finished = finished_.find(r.agent_id);
      r.agent_finished = finished != finished_.end() && finished->second == r.revision;
      const IdlAlignmentReport sample(r);
      if (Status s = report_writer_.Write(sample.sample()); !s) return s;
    }
    if (merged_changed) {
      const IdlMergedMap sample(merger_, options_.merger_id);
      if (Status s = merged_writer_.Write(sample.sample()); !s) return s;
      spdlog::info("merged map revision {}: {} agents, {} transmitters, {} hexagons",
                   merger_.merged_revision(), merger_.placement().size(),
                   merger_.merged().transmitters.size(), merger_.merged().visibility.num_cells());
    }
    return {};
  }

  bool joint_mode() const {
    return options_.occupancy_mode == MergerOptions::OccupancyMode::kJointLoopyBp;
  }

  // Takes up to kMaxOccupancyBatch samples, each converted (FromIdl) and
  // submitted; a bad one is logged and changes nothing. true: a submission
  // changed something.
  template <typename Sample, typename Submit>
  Result<bool> TakeAndSubmit(dds::Reader<Sample>& reader, const char* what, Submit submit) {
    bool changed = false;
    auto taken = reader.Take(
        [&](const Sample& sample, const dds::SampleMeta& meta) {
          if (!meta.valid_data) return;
          auto core = dds::FromIdl(sample);
          Result<bool> submitted =
              core ? submit(std::move(*core)) : Result<bool>(Error(core.error()));
          if (!submitted) {
            spdlog::warn("{} rejected: {}", what, submitted.error());
            return;
          }
          changed = changed || *submitted;
        },
        kMaxOccupancyBatch);
    if (!taken) return std::unexpected(taken.error());
    return changed;
  }
  static constexpr int kMaxOccupancyBatch = 64;

  // Takes what a reader holds and drops it, unread: the samples of the
  // other occupancy mode.
  template <typename Sample>
  static Status Drop(dds::Reader<Sample>& reader) {
    auto taken = reader.Take([](const Sample&, const dds::SampleMeta&) {});
    if (!taken) return std::unexpected(taken.error());
    return {};
  }

  // Occupancy maps (GNSS agents, docs/gnss.md): fused and published as they
  // change. In the joint loopy BP mode they are dropped undecoded: the
  // readings make the map.
  Status TakeOccupancy() {
    if (joint_mode()) return Drop(occupancy_);
    Result<bool> changed = TakeAndSubmit(
        occupancy_, "occupancy map",
        [&](occupancy::SparseOccupancyMap m) { return occupancy_fusion_.Submit(std::move(m)); });
    if (!changed) return std::unexpected(changed.error());
    if (!*changed) return {};
    dirty_ = true;  // the state file keeps the agents' occupancy maps too
    return PublishOccupancy();
  }

  // GNSS readings (joint loopy BP mode): converted here and handed to the
  // worker, which keeps each agent's latest batch and runs one loopy BP over
  // all of them on its own thread (merger/joint_occupancy_worker.h). Dropped
  // undecoded in the sum mode.
  Status TakeReadings() {
    if (!joint_mode()) return Drop(readings_);
    Result<bool> taken =
        TakeAndSubmit(readings_, "GNSS readings", [&](occupancy::GnssReadingsBatch b) {
          joint_->Submit(std::move(b));
          return Result<bool>(false);
        });
    if (!taken) return std::unexpected(taken.error());
    return {};
  }

  // The worker's rejections and its newest finished run, published on
  // fleetmap/merged_occupancy.
  Status PublishJointOutcome() {
    if (!joint_) return {};
    std::optional<JointOccupancyWorker::Outcome> outcome = joint_->TakeOutcome();
    if (!outcome) return {};
    for (const std::string& why : outcome->rejected)
      spdlog::warn("GNSS readings rejected: {}", why);
    if (!outcome->run) return {};
    const Result<occupancy::JointOccupancyRun>& run = *outcome->run;
    if (!run) {
      spdlog::warn("joint occupancy: {}", run.error());
      return {};
    }
    const dds::IdlMergedOccupancy sample(run->map, outcome->agents);
    if (Status s = merged_occupancy_writer_.Write(sample.sample()); !s) return s;
    spdlog::info(
        "merged occupancy revision {} (joint loopy BP{}): {} agents, {} fixes, {} readings, {} "
        "voxels, {} iterations{}, {:.2f} s",
        run->map.revision, run->warm_started ? ", warm start" : "", outcome->agents.size(),
        run->fixes, run->readings, run->map.keys.size(), run->iterations,
        run->converged ? " (converged)" : "", outcome->seconds);
    return {};
  }

  Status PublishOccupancy() {
    const std::vector<occupancy::SparseOccupancyMap> agents = occupancy_fusion_.agents();
    const dds::IdlMergedOccupancy sample(occupancy_fusion_.fused(), agents);
    if (Status s = merged_occupancy_writer_.Write(sample.sample()); !s) return s;
    spdlog::info("merged occupancy revision {}: {} agents, {} voxels",
                 occupancy_fusion_.fused().revision, agents.size(),
                 occupancy_fusion_.fused().keys.size());
    return {};
  }

  // Agents alive and lost, by their status heartbeats (HeartbeatMonitor:
  // a lease without one), the status reader's deadline (DeadlineMisses,
  // timed by Cyclone's threads: also a lapse while this loop was busy) or
  // the NOT_ALIVE state of their status instance (its writer unregistered,
  // or DDS saw its liveliness lapse), whichever comes first; each loss is
  // logged once. An agent's status that names its
  // last revision (finished) is relayed in that revision's report, which is
  // published again with agent_finished set when it was out already.
  Status TakeStatus() {
    const auto now = dds::HeartbeatMonitor::Clock::now();
    std::vector<AlignmentReport> relayed;
    std::set<std::string> heard;
    auto taken = status_.Take([&](const fleetmap_dds_AgentStatus& s, const dds::SampleMeta& meta) {
      const std::string agent = dds::IdlString(s.agent_id);
      if (!meta.valid_data) {
        if (meta.instance_state != DDS_IST_ALIVE && heartbeats_.Unregistered(agent)) {
          spdlog::info("agent {} is gone (its status writer unregistered or lost liveliness)",
                       agent);
        }
        return;
      }
      if (heartbeats_.Heard(agent, now)) spdlog::info("agent {} is alive", agent);
      heard.insert(agent);
      if (s.state != fleetmap_dds_kAgentFinished) return;
      const auto known = finished_.find(agent);
      if (known != finished_.end() && known->second == s.revision) return;
      finished_[agent] = s.revision;
      dirty_ = true;
      const auto report = merger_.reports().find(agent);
      if (report != merger_.reports().end() && report->second.revision == s.revision) {
        relayed.push_back(report->second);
      }
    });
    if (!taken) return std::unexpected(taken.error());
    if (!relayed.empty()) {
      if (Status s = Publish(relayed, /*merged_changed=*/false); !s) return s;
    }
    const double lease_s = std::chrono::duration<double>(heartbeats_.lease()).count();
    for (const std::string& agent : dds::StatusDeadlineMisses(*status_deadlines_, status_.get())) {
      if (heard.contains(agent)) {
        spdlog::info("agent {} was silent for {:g} s while the merger was busy, and is back",
                     agent, lease_s);
      } else if (heartbeats_.Unregistered(agent)) {
        spdlog::info("agent {} is gone (no status for {:g} s)", agent, lease_s);
      }
    }
    for (const std::string& agent : heartbeats_.Expire(now)) {
      spdlog::info("agent {} is gone (no status for {:g} s)", agent, lease_s);
    }
    return {};
  }

  Status MaybeSnapshot(std::chrono::steady_clock::time_point& last, bool force) {
    if (!state_path_ || !dirty_) return {};
    const auto now = std::chrono::steady_clock::now();
    if (!force && now - last < std::chrono::duration<double>(options_.snapshot_period_s)) return {};
    proto::MergerState state = merger_.ToState();
    occupancy_fusion_.AddToState(state);
    state.mutable_finished_revisions()->insert(finished_.begin(), finished_.end());
    if (Status s = WriteFileAtomically(*state_path_, state.SerializeAsString()); !s) return s;
    last = now;
    dirty_ = false;
    return {};
  }

  FleetMerger merger_;
  MergerOptions options_;
  std::optional<std::filesystem::path> state_path_;
  bool dirty_ = false;
  std::map<std::string, std::uint64_t> finished_;  // agent -> the revision its status named last
  dds::HeartbeatMonitor heartbeats_{dds::kStatusLease};
  std::unique_ptr<dds::Node> node_;
  // Declared before the status reader, so destroyed after it.
  std::unique_ptr<dds::DeadlineMisses> status_deadlines_;
  OccupancyFusion occupancy_fusion_;
  dds::Reader<fleetmap_dds_AgentMap> maps_;
  dds::Reader<fleetmap_dds_OccupancyMap> occupancy_;
  dds::Reader<fleetmap_dds_GnssReadings> readings_;
  dds::Writer<fleetmap_dds_MergedOccupancy> merged_occupancy_writer_;
  dds::Reader<fleetmap_dds_AgentStatus> status_;
  dds::Writer<fleetmap_dds_MergedMap> merged_writer_;
  dds::Writer<fleetmap_dds_AlignmentReport> report_writer_;
  dds::WaitSet waitset_;
  PendingMaps pending_;
  // Last: destroyed (their threads joined) before the waitset they wake,
  // the reader the decoder takes from and pending_.
  std::unique_ptr<JointOccupancyWorker> joint_;
  std::unique_ptr<AgentMapDecoder> decoder_;
};

int Main(int argc, char** argv) {
  (void)KeepLargeBlocksInHeap();  // maps of megabytes decoded and freed per update
  Args args;
  CLI::App app(
      "fleetmap-merger: aligns every agent's map into one global map and publishes it "
      "(docs/merger.md).");
  app.set_version_flag("--version", VersionText("fleetmap-merger"));
  app.add_option("-c,--config", args.config, "merger config (proto MergerConfig, text format)")
      ->capture_default_str();
  app.add_option("--state-dir", args.state_dir,
                 "directory of the persisted state; restored at start, written atomically");
  app.add_option("--domain", args.domain, "DDS domain id (overrides dds.domain_id)");
  app.add_option("--partition", args.partition, "DDS partition (overrides dds.partition)");
  app.add_option("--anchor", args.anchor, "agent defining the global frame (overrides config)");
  app.add_option("--merger-id", args.merger_id, "key of the merged map (overrides config)");
  app.add_option("--log-level", args.log_level, "trace, debug, info, warn, error")
      ->check(CLI::IsMember({"trace", "debug", "info", "warn", "error"}))
      ->capture_default_str();
  CLI11_PARSE(app, argc, argv);
  spdlog::set_default_logger(spdlog::stderr_color_mt("merger"));
  spdlog::set_level(spdlog::level::from_str(args.log_level));

  proto::MergerConfig config;
  if (Status s = ReadTextProtoFile(args.config, config); !s) {
    std::cerr << "fleetmap-merger: " << s.error() << "\n";
    return 2;
  }
  if (args.anchor) config.set_anchor_agent_id(*args.anchor);
  if (args.merger_id) config.set_merger_id(*args.merger_id);
  if (args.domain) config.mutable_dds()->set_domain_id(*args.domain);
  if (args.partition) config.mutable_dds()->set_partition(*args.partition);
  Result<MergerOptions> options = MergerOptionsFromProto(config, args.config);
  if (!options) {
    std::cerr << "fleetmap-merger: " << options.error() << "\n";
    return 2;
  }
  Result<dds::DdsOptions> dds_options = dds::DdsOptionsFromProto(config.dds(), args.config);
  if (!dds_options) {
    std::cerr << "fleetmap-merger: " << dds_options.error() << "\n";
    return 2;
  }

  std::optional<std::filesystem::path> state_path;
  std::optional<FleetMerger> merger;
  OccupancyFusion occupancy(options->merger_id);
  std::map<std::string, std::uint64_t> finished;  // restored with the state
  if (args.state_dir) {
    std::error_code ec;
    std::filesystem::create_directories(*args.state_dir, ec);
    if (ec) {
      std::cerr << "fleetmap-merger: --state-dir " << *args.state_dir << ": " << ec.message()
                << "\n";
      return 2;
    }
    state_path = std::filesystem::path(*args.state_dir) / kStateFile;
    if (std::filesystem::exists(*state_path)) {
      Result<std::string> bytes = ReadWholeFile(*state_path);
      proto::MergerState state;
      if (!bytes || !state.ParseFromString(*bytes)) {
        std::cerr << "fleetmap-merger: " << state_path->string() << ": "
                  << (bytes ? "not a MergerState protobuf" : bytes.error()) << " (left as it is)\n";
        return 2;
      }
      Result<FleetMerger> restored = FleetMerger::FromState(state, *options);
      if (!restored) {
        std::cerr << "fleetmap-merger: " << state_path->string() << ": " << restored.error()
                  << " (left as it is)\n";
        return 2;
      }
      Result<OccupancyFusion> restored_occupancy =
          OccupancyFusion::FromState(state, options->merger_id);
      if (!restored_occupancy) {
        std::cerr << "fleetmap-merger: " << state_path->string() << ": "
                  << restored_occupancy.error() << " (left as it is)\n";
        return 2;
      }
      merger.emplace(std::move(*restored));
      occupancy = std::move(*restored_occupancy);
      finished.insert(state.finished_revisions().begin(), state.finished_revisions().end());
      spdlog::info(
          "restored {} agents and merged map revision {}, {} occupancy maps and merged occupancy "
          "revision {} from {}",
          merger->reports().size(), merger->merged_revision(), occupancy.agents().size(),
          occupancy.fused().revision, state_path->string());
    }
  }
  if (!merger) merger.emplace(*options);

  InstallStopHandlers();
  MergerService service(std::move(*merger), std::move(occupancy), *options, state_path,
                        std::move(finished));
  if (Status s = service.Open(*dds_options); !s) {
    std::cerr << "fleetmap-merger: " << s.error() << "\n";
    return 1;
  }
  spdlog::info("merger {} on domain {} partition {} (CYCLONEDDS_URI={})", options->merger_id,
               dds_options->domain_id, dds_options->partition, dds::UseDefaultDdsConfig());
  if (Status s = service.Run(); !s) {
    std::cerr << "fleetmap-merger: " << s.error() << "\n";
    return 1;
  }
  return 0;
}

}  // namespace
}  // namespace fleetmap

int main(int argc, char** argv) { return fleetmap::Main(argc, argv); }

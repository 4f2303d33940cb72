// Integration tests of the fleet: real fleetmap-merger and fleetmap-agent
// processes over Cyclone DDS on loopback (config/cyclonedds-localhost.xml),
// each test on its own domain id and partition. Every process a test starts
// is a ChildProcess, stopped when the test ends, also on failure.
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <functional>
#include <random>
#include <sstream>
#include <thread>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "core/io/map_file.h"
#include "core/io/text_proto.h"
#include "core/occupancy/joint_occupancy.h"
#include "core/occupancy/sparse_occupancy.h"
#include "merger/merger_messages.h"
#include "tests/testing/subprocess.h"
#include "tests/testing/temp_dir.h"
#include "tests/testing/test_maps.h"
#include "tools/process/child_process.h"
#include "transport/convert.h"
#include "transport/topics.h"

namespace fleetmap {
namespace {

using ::testing::HasSubstr;
using ::testing::Not;
using Clock = std::chrono::steady_clock;

const std::string kAgent = FLEETMAP_AGENT_BIN;
const std::string kMerger = FLEETMAP_MERGER_BIN;
const std::string kCli = FLEETMAP_CLI;
const std::string kScenario = FLEETMAP_SOURCE_DIR "/config/scenarios/symmetric_room.txtpb";
const std::string kMergerConfig = FLEETMAP_SOURCE_DIR "/config/merger.txtpb";

// A partition no other test run shares.
std::string UniquePartition(const std::string& name) {
  return "test-" + name + "-" + std::to_string(getpid());
}

std::string Slurp(const std::filesystem::path& path) {
  std::ifstream in(path);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// Polls until pred() or timeout; returns pred().
bool WaitFor(const std::function<bool()>& pred, std::chrono::milliseconds timeout) {
  const auto deadline = Clock::now() + timeout;
  while (!pred()) {
    if (Clock::now() > deadline) return pred();
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return true;
}

// The test's own DDS participant: publishes agent maps, hears reports and
// merged maps.
class Bus {
 public:
  Bus(std::uint32_t domain, const std::string& partition) {
    auto node = dds::Node::Open(domain, partition);
    EXPECT_TRUE(node) << node.error();
    node_ = std::move(*node);
    for (Status s :
         {node_->endpoints.Open(writer_), node_->endpoints.Open(merged_reader_),
          node_->endpoints.Open(report_reader_), node_->endpoints.Open(status_reader_)}) {
      EXPECT_TRUE(s) << s.error();
    }
  }

  void Publish(const HybridMap& map) { Publish(dds::IdlAgentMap(map).sample()); }
  void Publish(const fleetmap_dds_AgentMap& sample) {
    const Status s = writer_.Write(sample);
    ASSERT_TRUE(s) << s.error();
  }

  // Takes whatever arrived.
  void Poll() {
    (void)merged_reader_.Take([this](const fleetmap_dds_MergedMap& s, const dds::SampleMeta& meta) {
      if (!meta.valid_data) return;
      auto m = MergedMapFromIdl(s);
      ASSERT_TRUE(m) << m.error();
      merged = std::move(*m);
      ++merged_samples;
    });
    (void)report_reader_.Take(
        [this](const fleetmap_dds_AlignmentReport& s, const dds::SampleMeta& meta) {
          if (!meta.valid_data) return;
          AlignmentReport r = ReportFromIdl(s);
          reports.push_back(r);
          latest_report[r.agent_id] = r;
        });
    (void)status_reader_.Take(
        [this](const fleetmap_dds_AgentStatus& s, const dds::SampleMeta& meta) {
          if (meta.valid_data) status[dds::IdlString(s.agent_id)] = {s.state, s.revision};
        });
  }
  bool WaitFor(const std::function<bool()>& pred, std::chrono::milliseconds timeout) {
    return fleetmap::WaitFor(
        [&] {
          Poll();
          return pred();
        },
        timeout);
  }
  const AlignmentReport* ReportFor(const std::string& agent, std::uint64_t revision) const {
    for (const AlignmentReport& r : reports) {
      if (r.agent_id == agent && r.revision == revision) return &r;
    }
    return nullptr;
  }

  std::optional<MergedMapMessage> merged;
  int merged_samples = 0;
  std::vector<AlignmentReport> reports;
  std::map<std::string, AlignmentReport> latest_report;
  std::map<std::string, std::pair<std::uint32_t, std::uint64_t>> status;  // state, revision

 private:
  std::unique_ptr<dds::Node> node_;
  dds::Writer<fleetmap_dds_AgentMap> writer_;
  dds::Reader<fleetmap_dds_MergedMap> merged_reader_;
  dds::Reader<fleetmap_dds_AlignmentReport> report_reader_;
  dds::Reader<fleetmap_dds_AgentStatus> status_reader_;
};

// A merged map's content without what differs between runs by design: its
// revision and creation time.
std::string Content(HybridMap map) {
  map.revision = 0;
  map.creation_time_unix_ns = 0;
  return ToProto(map).SerializeAsString();
}

ChildProcess Start(const std::vector<std::string>& argv, const std::filesystem::path& log) {
  auto p = ChildProcess::Spawn(argv, log);
  EXPECT_TRUE(p) << p.error();
  return std::move(*p);
}

// Merges more than the shipped, cautious config on the symmetric room (right
// or wrong alike): for tests of the machinery, not of matching quality.
std::filesystem::path PermissiveConfig(const std::filesystem::path& dir) {
  const auto path = dir / "merger-permissive.txtpb";
  std::ofstream(path) << "matching { association_distance_m: 2.0 min_common_cells: 3 "
                         "accept_first_without_overlap: false v_threshold: 0.1 }\n";
  return path;
}

ChildProcess StartMerger(std::uint32_t domain, const std::string& partition,
                         const std::filesystem::path& dir, const std::string& log_name,
                         std::optional<std::filesystem::path> state = std::nullopt,
                         const std::string& config = kMergerConfig,
                         const std::string& anchor = "agent01") {
  std::vector<std::string> argv = {
      kMerger,       "--config", config,     "--domain", std::to_string(domain),
      "--partition", partition,  "--anchor", anchor};
  if (state) {
    argv.push_back("--state-dir");
    argv.push_back(state->string());
  }
  return Start(argv, dir / log_name);
}

ChildProcess StartAgent(std::uint32_t domain, const std::string& partition, int track, double rate,
                        const std::filesystem::path& dir, double wait_for_merge = 30.0) {
  return Start({kAgent, "--scenario", kScenario, "--track", std::to_string(track), "--rate",
                std::to_string(rate), "--publish-period", "3", "--wait-for-merge",
                std::to_string(wait_for_merge), "--domain", std::to_string(domain), "--partition",
                partition},
               dir / ("agent" + std::to_string(track) + ".log"));
}

// Waits for the agents to end and expects exit status 0 from each.
void ExpectAgentsSucceed(std::vector<ChildProcess>& agents, const std::filesystem::path& dir,
                         Bus& bus) {
  for (ChildProcess& a : agents) {
    ASSERT_TRUE(bus.WaitFor([&] { return a.Poll().has_value(); }, std::chrono::seconds(90)))
        << "agent pid " << a.pid() << " still running";
    EXPECT_EQ(*a.Poll(), 0) << Slurp(dir / "agent1.log");
  }
}

// The pids "fleetmap fleet" announces on its first line: merger, then agents.
std::vector<pid_t> AnnouncedPids(const std::string& log) {
  std::vector<pid_t> pids;
  const auto merger = log.find("merger (pid ");
  if (merger == std::string::npos) return pids;
  pids.push_back(std::stoi(log.substr(merger + 12)));
  const auto agents = log.find("(pids ", merger);
  if (agents == std::string::npos) return pids;
  std::istringstream in(log.substr(agents + 6, log.find(')', agents) - agents - 6));
  for (pid_t p; in >> p;) pids.push_back(p);
  return pids;
}

// What a GNSS fleet test reads off the topics: every agent's latest sample
// of Sample (occupancy maps or readings, as FromIdl gives them) and the
// latest merged occupancy with the agent revisions it names.
template <typename Sample>
struct GnssWatch {
  using Core = std::remove_cvref_t<decltype(*dds::FromIdl(std::declval<const Sample&>()))>;
  std::unique_ptr<dds::Node> node;  // before the readers: destroyed after them
  dds::Reader<Sample> agents_reader;
  dds::Reader<fleetmap_dds_MergedOccupancy> merged_reader;
  std::map<std::string, Core> latest;
  std::optional<occupancy::SparseOccupancyMap> fused;
  std::map<std::string, std::uint64_t> fused_revisions;

  // A node on the domain and partition, with both readers.
  static std::unique_ptr<GnssWatch> Open(std::uint32_t domain, const std::string& partition) {
    auto watch = std::make_unique<GnssWatch>();
    auto node = dds::Node::Open(domain, partition);
    EXPECT_TRUE(node) << node.error();
    if (!node) return nullptr;
    watch->node = std::move(*node);
    EXPECT_TRUE(watch->node->endpoints.Open(watch->agents_reader));
    EXPECT_TRUE(watch->node->endpoints.Open(watch->merged_reader));
    return watch;
  }

  void Poll() {
    (void)agents_reader.Take([&](const Sample& s, const dds::SampleMeta& meta) {
      if (!meta.valid_data) return;
      auto m = dds::FromIdl(s);
      ASSERT_TRUE(m) << m.error();
      auto& slot = latest[m->agent_id];
      if (m->revision > slot.revision) slot = std::move(*m);
    });
    (void)merged_reader.Take(
        [&](const fleetmap_dds_MergedOccupancy& s, const dds::SampleMeta& meta) {
          if (!meta.valid_data) return;
          auto m = dds::FromIdl(s.occupancy);
          ASSERT_TRUE(m) << m.error();
          fused = std::move(*m);
          fused_revisions.clear();
          for (std::uint32_t i = 0; i < s.agent_ids._length; ++i) {
            fused_revisions[dds::IdlString(s.agent_ids._buffer[i])] = s.agent_revisions._buffer[i];
          }
        });
  }
  // The merged occupancy names the latest revision of each of n agents.
  bool FusedLatest(std::size_t n) {
    if (latest.size() != n || fused_revisions.size() != n) return false;
    for (const auto& [agent, m] : latest) {
      if (fused_revisions[agent] != m.revision) return false;
    }
    return true;
  }
};

// The city block's walker1 and walker2 as GNSS agents at 60 times real
// time: their 178 s take about 3 s, so that the test's own readers have
// discovered an agent before it publishes its last map. Unthrottled (rate
// 0) an agent published everything within milliseconds of starting and left
// once the merger had fused it, and on a loaded machine (CI beside the
// results scripts, 2026-12-24) the test's reader had not matched it by then
// and never saw its maps.
std::vector<ChildProcess> StartGnssAgents(std::uint32_t domain, const std::string& partition,
                                          const std::filesystem::path& dir,
                                          const std::vector<std::string>& extra) {
  std::vector<ChildProcess> agents;
  for (const std::string walker : {"walker1", "walker2"}) {
    std::vector<std::string> argv = {kAgent,
                                     "--gnss-scene",
                                     FLEETMAP_SOURCE_DIR "/config/gnss/city_block.txtpb",
                                     "--gnss-receiver",
                                     walker,
                                     "--rate",
                                     "60",
                                     "--domain",
                                     std::to_string(domain),
                                     "--partition",
                                     partition};
    argv.insert(argv.end(), extra.begin(), extra.end());
    agents.push_back(Start(argv, dir / (walker + ".log")));
  }
  return agents;
}

// GNSS mode end to end (issue 5): two agents map two walkers of the city
// block by log-odds and publish occupancy maps; the merger fuses them. The
// merged occupancy names both agents' last revisions and equals the fusion
// of the maps the agents published (read off the topic here).
TEST(FleetIntegrationTest, GnssAgentsOccupancyMapsAreFusedByTheMerger) {
  testing::ScopedTempDir dir;
  const std::string partition = UniquePartition("gnss");
  constexpr std::uint32_t kDomain = 77;
  auto watch_ptr = GnssWatch<fleetmap_dds_OccupancyMap>::Open(kDomain, partition);
  ASSERT_TRUE(watch_ptr);
  auto& watch = *watch_ptr;
  const auto state = dir.path() / "state";
  std::optional<ChildProcess> merger;
  merger.emplace(StartMerger(kDomain, partition, dir.path(), "merger.log", state));
  std::vector<ChildProcess> agents = StartGnssAgents(
      kDomain, partition, dir.path(), {"--publish-period", "60", "--wait-for-merge", "30"});
  const auto done = [&] {
    watch.Poll();
    for (ChildProcess& a : agents) {
      if (!a.Poll()) return false;
    }
    return watch.FusedLatest(2);
  };
  ASSERT_TRUE(WaitFor(done, std::chrono::seconds(120)))
      << Slurp(dir.path() / "walker1.log") << Slurp(dir.path() / "merger.log");
  auto& latest = watch.latest;
  auto& fused = watch.fused;
  auto& fused_revisions = watch.fused_revisions;
  const auto poll = [&] { watch.Poll(); };
  for (ChildProcess& a : agents) EXPECT_EQ(*a.Poll(), 0);
  EXPECT_THAT(Slurp(dir.path() / "walker1.log"), HasSubstr("fused into merged occupancy"));
  std::vector<occupancy::SparseOccupancyMap> last;
  for (const auto& [agent, map] : latest) last.push_back(map);
  const auto expected = occupancy::FuseOccupancy(last, "merger");
  ASSERT_TRUE(expected) << expected.error();
  ASSERT_TRUE(fused);
  EXPECT_EQ(fused->frame_id, expected->frame_id);
  EXPECT_EQ(fused->keys, expected->keys);
  EXPECT_EQ(fused->log_odds, expected->log_odds);
  EXPECT_GT(fused->keys.size(), std::max(last[0].keys.size(), last[1].keys.size()));

  // A merger restarted from its state directory, the agents gone, publishes
  // the same fused map at once, with the same revision.
  EXPECT_EQ(merger->Stop(), 0) << Slurp(dir.path() / "merger.log");
  const occupancy::SparseOccupancyMap before = *fused;
  fused.reset();
  fused_revisions.clear();
  merger.emplace(StartMerger(kDomain, partition, dir.path(), "merger2.log", state));
  ASSERT_TRUE(WaitFor(
      [&] {
        poll();
        return fused.has_value();
      },
      std::chrono::seconds(60)))
      << Slurp(dir.path() / "merger2.log");
  EXPECT_EQ(fused->revision, before.revision);
  EXPECT_EQ(fused->keys, before.keys);
  EXPECT_EQ(fused->log_odds, before.log_odds);
  EXPECT_EQ(fused_revisions.size(), 2u);
  EXPECT_THAT(Slurp(dir.path() / "merger2.log"), HasSubstr("2 occupancy maps"));
  EXPECT_EQ(merger->Stop(), 0);
}

TEST(FleetIntegrationTest, AJointLoopyBpMergerMapsEveryGnssAgentsReadingsTogether) {
  testing::ScopedTempDir dir;
  const std::string partition = UniquePartition("joint");
  constexpr std::uint32_t kDomain = 78;
  auto watch_ptr = GnssWatch<fleetmap_dds_GnssReadings>::Open(kDomain, partition);
  ASSERT_TRUE(watch_ptr);
  auto& watch = *watch_ptr;
  // The shipped merger config in the joint mode, without the warm start so
  // that its last map is a function of the last readings alone; K = 10.
  std::string config = Slurp(kMergerConfig);
  for (const auto& [from, to] :
       {std::pair<std::string, std::string>{"occupancy_mode: \"sum_log_odds\"",
                                            "occupancy_mode: \"joint_loopy_bp\""},
        {"warm_start: true", "warm_start: false"},
        {"particles_per_fix: 30", "particles_per_fix: 10"}}) {
    ASSERT_NE(config.find(from), std::string::npos) << from;
    config.replace(config.find(from), from.size(), to);
  }
  const auto config_path = dir.path() / "merger-joint.txtpb";
  std::ofstream(config_path) << config;
  ChildProcess merger =
      StartMerger(kDomain, partition, dir.path(), "merger.log", std::nullopt, config_path.string());
  std::vector<ChildProcess> agents = StartGnssAgents(
      kDomain, partition, dir.path(),
      {"--publish-period", "120", "--gnss-publish-readings", "--wait-for-merge", "60"});
  const auto done = [&] {
    watch.Poll();
    for (ChildProcess& a : agents) {
      if (!a.Poll()) return false;
    }
    return watch.FusedLatest(2);
  };
  const auto& latest = watch.latest;
  const auto& fused = watch.fused;
  ASSERT_TRUE(WaitFor(done, std::chrono::seconds(180)))
      << Slurp(dir.path() / "walker1.log") << Slurp(dir.path() / "merger.log");
  for (ChildProcess& a : agents) EXPECT_EQ(*a.Poll(), 0);
  EXPECT_THAT(Slurp(dir.path() / "walker2.log"), HasSubstr("fused into merged occupancy"));
  EXPECT_THAT(Slurp(dir.path() / "merger.log"), HasSubstr("(joint loopy BP)"));
  // The merger's map is the joint loopy BP of the agents' last readings.
  occupancy::JointOccupancyOptions options;
  options.particles_per_fix = 10;
  options.warm_start = false;
  occupancy::JointOccupancyMapper offline("merger", options);
  for (const auto& [agent, batch] : latest) ASSERT_TRUE(offline.Submit(batch));
  const auto expected = offline.Run();
  ASSERT_TRUE(expected) << expected.error();
  ASSERT_TRUE(fused);
  EXPECT_EQ(fused->frame_id, latest.begin()->second.frame_id);
  EXPECT_FALSE(fused->keys.empty());
  EXPECT_EQ(fused->keys, expected->map.keys);
  EXPECT_EQ(fused->log_odds, expected->map.log_odds);
  EXPECT_EQ(merger.Stop(), 0);
}

TEST(FleetIntegrationTest, FleetCommandRunsMergesAndStopsEveryProcess) {
  testing::ScopedTempDir dir;
  const std::string partition = UniquePartition("fleet");
  const auto r = testing::RunCommand(
      {kCli, "fleet", "--scenario", kScenario, "--agents", "3", "--rate", "0", "--domain", "51",
       "--partition", partition, "--out", dir.path().string(), "--merger-config", kMergerConfig},
      180);
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_THAT(r.out, HasSubstr("agent01"));
  EXPECT_THAT(r.out, HasSubstr("agents merged into merged map revision"));
  const nlohmann::json summary = nlohmann::json::parse(Slurp(dir.path() / "summary.json"));
  ASSERT_EQ(summary["agents"].size(), 3u);
  // The command line that reproduces the run, --out left out.
  EXPECT_EQ(summary["command"], "fleetmap fleet --scenario " + std::string(kScenario) +
                                    " --agents 3 --rate 0 --domain 51 --partition " + partition +
                                    " --merger-config " + kMergerConfig);
  int merged = 0;
  for (const auto& a : summary["agents"]) {
    EXPECT_NE(a["verdict"], "no report") << a.dump();
    if (a["verdict"] == "merged" || a["verdict"] == "anchor") ++merged;
  }
  EXPECT_EQ(summary["agents_merged"], merged);
  EXPECT_GE(merged, 1);  // the anchor at least
  const Result<HybridMap> map = ReadMapFile(dir.path() / "merged.fmap");
  ASSERT_TRUE(map) << map.error();
  EXPECT_FALSE(map->visibility.empty());
  EXPECT_GT(std::filesystem::file_size(dir.path() / "merged.png"), 1000u);
  // Every process it started is gone.
  const std::vector<pid_t> pids = AnnouncedPids(r.err);
  ASSERT_EQ(pids.size(), 4u) << r.err;
  for (const pid_t p : pids) EXPECT_NE(kill(p, 0), 0) << "pid " << p << " still running";
}

// --agent-config reaches every agent (its Channel-SLAM options, logged at
// its start), while the fleet still sets each agent's track, seed and DDS;
// a bad agent config or a GNSS one is refused before anything starts.
TEST(FleetIntegrationTest, FleetCommandGivesEveryAgentItsConfig) {
  testing::ScopedTempDir dir;
  const auto config = dir.path() / "agents.txtpb";
  std::ofstream(config) << "scenario: \"elsewhere.txtpb\" track: 9 seed: 5\n"
                           "slam { transmitter_particles: 60 regularization: 0.25 "
                           "count_before_first_sighting: false }\n"
                           "dds { domain_id: 3 partition: \"other\" }\n";
  const std::string partition = UniquePartition("fleetcfg");
  const auto r = testing::RunCommand(
      {kCli, "fleet", "--scenario", kScenario, "--agents", "2", "--rate", "0", "--domain", "60",
       "--partition", partition, "--out", (dir.path() / "out").string(), "--merger-config",
       kMergerConfig, "--agent-config", config.string()},
      180);
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  const nlohmann::json summary = nlohmann::json::parse(Slurp(dir.path() / "out/summary.json"));
  EXPECT_EQ(summary["agent_config"], config.string());
  ASSERT_EQ(summary["agents"].size(), 2u);
  for (const char* id : {"agent01", "agent02"}) {
    const std::string log = Slurp(dir.path() / "out/logs" / (std::string(id) + ".log"));
    EXPECT_THAT(log, HasSubstr(std::string(id) +
                               ": Channel-SLAM: 100 user particles, 60 particles per new "
                               "transmitter, regularization 0.25, counting before the first "
                               "sighting off"))
        << log;
  }
  EXPECT_GE(summary["agents_merged"].get<int>(), 1);

  // A refused config: exit 2 with the message, and no process started.
  const auto refused = [&](const std::string& name, const std::string& text) {
    const auto path = dir.path() / name;
    if (!text.empty()) std::ofstream(path) << text;
    const auto run = testing::RunCommand(
        {kCli, "fleet", "--scenario", kScenario, "--agents", "2", "--domain", "60", "--partition",
         partition, "--out", (dir.path() / "refused").string(), "--agent-config", path.string()});
    EXPECT_EQ(run.exit_code, 2) << name;
    EXPECT_TRUE(AnnouncedPids(run.err).empty()) << run.err;
    return run.err;
  };
  const std::string bad = refused("bad.txtpb", "slam { regularization: -1 }\n");
  EXPECT_THAT(bad, HasSubstr("--agent-config: " + (dir.path() / "bad.txtpb").string() +
                             ": slam.regularization"));
  EXPECT_THAT(bad, HasSubstr("-1"));
  EXPECT_THAT(refused("gnss.txtpb", "gnss { log: \"x.nmea\" }\n"),
              HasSubstr((dir.path() / "gnss.txtpb").string() + ": gnss:"));
  EXPECT_THAT(refused("none.txtpb", ""), HasSubstr("none.txtpb"));
}

// fleetmap watch follows a fleet it did not start: every agent's reports and
// the merged map as they change, the latest kept in -o DIR; with
// --until-finished it ends when the agents have finished and the merged map
// is settled. With nothing on its partition it ends at --timeout, status 1.
TEST(FleetIntegrationTest, WatchFollowsAFleetAndKeepsItsMergedMap) {
  testing::ScopedTempDir dir;
  const std::string partition = UniquePartition("watch");
  ChildProcess merger = StartMerger(62, partition, dir.path(), "merger.log");
  std::vector<ChildProcess> agents;
  agents.push_back(StartAgent(62, partition, 1, 0.0, dir.path()));
  agents.push_back(StartAgent(62, partition, 10, 0.0, dir.path()));
  const auto out = dir.path() / "watched";
  const auto r = testing::RunCommand({kCli, "watch", "--domain", "62", "--partition", partition,
                                      "-o", out.string(), "--until-finished", "--timeout", "120"},
                                     150);
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  for (const char* id : {"agent01", "agent10"}) {
    EXPECT_THAT(r.out, HasSubstr(std::string(id) + " finished"));
    EXPECT_THAT(r.out, HasSubstr(std::string(id) + " revision "));
  }
  EXPECT_THAT(r.out, HasSubstr("agent01 revision"));
  EXPECT_THAT(r.out, HasSubstr(": anchor: defines the global frame"));
  EXPECT_THAT(r.out, HasSubstr("merged map revision"));
  // The files hold the settled merged map and the last reports.
  const nlohmann::json merged = nlohmann::json::parse(Slurp(out / "merged_summary.json"));
  EXPECT_EQ(merged["anchor"], "agent01");
  EXPECT_FALSE(merged["provisional"].get<bool>());
  const Result<HybridMap> map = ReadMapFile(out / "merged.fmap");
  ASSERT_TRUE(map) << map.error();
  EXPECT_EQ(map->revision, merged["revision"].get<std::uint64_t>());
  EXPECT_EQ(map->transmitters.size(), merged["transmitters"].get<std::size_t>());
  EXPECT_GT(std::filesystem::file_size(out / "merged.png"), 1000u);
  const nlohmann::json reports = nlohmann::json::parse(Slurp(out / "reports.json"));
  ASSERT_EQ(reports.size(), 2u) << reports.dump();
  EXPECT_EQ(reports[0]["agent"], "agent01");
  EXPECT_EQ(reports[0]["verdict"], "anchor");
  EXPECT_FALSE(reports[1]["provisional"].get<bool>());
  // The merged map's agents are the ones the reports call merged or anchor.
  std::size_t in = 0;
  for (const auto& rep : reports) in += rep["verdict"] == "anchor" || rep["verdict"] == "merged";
  EXPECT_EQ(merged["agents"].size(), in);
  Bus bus(62, partition);
  ExpectAgentsSucceed(agents, dir.path(), bus);

  // Started after both agents exited, watch hears no status, only the
  // merger's reports, which relay that each agent finished.
  // --quiet: agents' states and merged map revisions, no report lines.
  const auto late = testing::RunCommand({kCli, "watch", "--domain", "62", "--partition", partition,
                                         "--until-finished", "--timeout", "30", "--quiet"},
                                        60);
  EXPECT_EQ(late.exit_code, 0) << late.out << late.err;
  EXPECT_THAT(late.out, HasSubstr("agent01 finished"));
  EXPECT_THAT(late.out, HasSubstr("agent10 finished"));
  EXPECT_THAT(late.out, HasSubstr("merged map revision"));
  EXPECT_THAT(late.out, Not(HasSubstr("agent01 revision")));
  EXPECT_EQ(merger.Stop(), 0);

  const auto empty = testing::RunCommand({kCli, "watch", "--domain", "62", "--partition",
                                          UniquePartition("nobody"), "--timeout", "1.5"},
                                         30);
  EXPECT_EQ(empty.exit_code, 1);
  EXPECT_THAT(empty.err, HasSubstr("no merged map on domain 62"));
}

// That an agent finished survives a merger restart: a merger restored from
// its state relays it in the agent's report although the agent exited
// before the restart, so a watch started then still ends.
TEST(FleetIntegrationTest, AFinishedAgentStaysFinishedAcrossAMergerRestart) {
  testing::ScopedTempDir dir;
  const std::string partition = UniquePartition("finished-restart");
  const auto state = dir.path() / "state";
  std::optional<ChildProcess> merger;
  merger.emplace(StartMerger(68, partition, dir.path(), "merger.log", state));
  std::vector<ChildProcess> agents;
  agents.push_back(StartAgent(68, partition, 1, 0.0, dir.path()));
  agents.push_back(StartAgent(68, partition, 10, 0.0, dir.path()));
  {
    Bus bus(68, partition);
    ExpectAgentsSucceed(agents, dir.path(), bus);
  }
  // The last finished status may come a moment after the report the agent
  // waited for: a watch that ends shows the merger has relayed both.
  const auto before = testing::RunCommand({kCli, "watch", "--domain", "68", "--partition",
                                           partition, "--until-finished", "--timeout", "30"},
                                          60);
  ASSERT_EQ(before.exit_code, 0) << before.out << before.err;
  EXPECT_EQ(merger->Stop(), 0);
  merger.emplace(StartMerger(68, partition, dir.path(), "merger2.log", state));
  const auto after = testing::RunCommand({kCli, "watch", "--domain", "68", "--partition", partition,
                                          "--until-finished", "--timeout", "30"},
                                         60);
  EXPECT_EQ(after.exit_code, 0) << after.out << after.err << Slurp(dir.path() / "merger2.log");
  EXPECT_THAT(after.out, HasSubstr("agent01 finished"));
  EXPECT_THAT(after.out, HasSubstr("agent10 finished"));
  EXPECT_THAT(Slurp(dir.path() / "merger2.log"), HasSubstr("restored 2 agents"));
  EXPECT_EQ(merger->Stop(), 0);
}

// fleetmap watch on a fleet of GNSS agents: the merged occupancy as it
// changes, kept as an OctoMap file, until both agents have finished and it
// holds their last revisions.
TEST(FleetIntegrationTest, WatchKeepsTheMergedOccupancyOfGnssAgents) {
  testing::ScopedTempDir dir;
  const std::string partition = UniquePartition("watch-gnss");
  ChildProcess merger = StartMerger(64, partition, dir.path(), "merger.log");
  std::vector<ChildProcess> agents = StartGnssAgents(64, partition, dir.path(), {});
  const auto out = dir.path() / "watched";
  const auto r = testing::RunCommand({kCli, "watch", "--domain", "64", "--partition", partition,
                                      "-o", out.string(), "--until-finished", "--timeout", "120"},
                                     150);
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_THAT(r.out, HasSubstr("walker1 finished"));
  EXPECT_THAT(r.out, HasSubstr("walker2 finished"));
  EXPECT_THAT(r.out, HasSubstr("merged occupancy revision"));
  EXPECT_THAT(r.out, HasSubstr("2 agents (walker1@"));
  EXPECT_THAT(r.out, HasSubstr("voxels of 5 m in enu:"));
  EXPECT_THAT(r.err, Not(HasSubstr("done.")));  // OctoMap's writer kept quiet
  EXPECT_THAT(Slurp(out / "merged_occupancy.bt"),
              ::testing::StartsWith("# Octomap OcTree binary file"));
  EXPECT_FALSE(std::filesystem::exists(out / "merged.fmap"));  // no hybrid map in this fleet
  for (ChildProcess& a : agents) {
    EXPECT_TRUE(WaitFor([&] { return a.Poll().has_value(); }, std::chrono::seconds(60)));
  }
  EXPECT_EQ(merger.Stop(), 0);
}

// An agent that stops sending (SIGSTOP: hung, or cut off) is logged gone
// by the merger within its status lease and alive again when it resumes,
// whether or not Cyclone hands the NOT_ALIVE instance state over
// (dds::HeartbeatMonitor; docs/dds.md). Loopback, so it runs without root,
// unlike the LAN outage test.
TEST(FleetIntegrationTest, TheMergerNoticesAStoppedAgentAndItsReturn) {
  testing::ScopedTempDir dir;
  const std::string partition = UniquePartition("stopped");
  ChildProcess merger = StartMerger(70, partition, dir.path(), "merger.log");
  std::vector<ChildProcess> agents;
  agents.push_back(StartAgent(70, partition, 1, 1.0, dir.path()));  // real time: ~30 s
  const auto log = dir.path() / "merger.log";
  ASSERT_TRUE(
      WaitFor([&] { return Slurp(log).find("agent agent01 is alive") != std::string::npos; },
              std::chrono::seconds(30)))
      << Slurp(log);
  agents[0].Signal(SIGSTOP);
  const auto stopped = std::chrono::steady_clock::now();
  EXPECT_TRUE(WaitFor([&] { return Slurp(log).find("agent agent01 is gone") != std::string::npos; },
                      std::chrono::seconds(15)))
      << Slurp(log);
  // Not before the lease is over: 3 s after the last heartbeat, which came
  // at most 0.5 s before the stop (2 s: a bound, not a timing).
  EXPECT_GE(std::chrono::steady_clock::now() - stopped, std::chrono::milliseconds(2000));
  agents[0].Signal(SIGCONT);
  const auto alive_again = [&] {
    const std::string text = Slurp(log);
    const auto gone = text.find("agent agent01 is gone");
    return gone != std::string::npos &&
           text.find("agent agent01 is alive", gone) != std::string::npos;
  };
  EXPECT_TRUE(WaitFor(alive_again, std::chrono::seconds(15))) << Slurp(log);
  agents[0].Stop();
  EXPECT_EQ(merger.Stop(), 0);
}

TEST(FleetIntegrationTest, CtrlCStopsEveryProcessTheFleetStarted) {
  testing::ScopedTempDir dir;
  const auto log = dir.path() / "fleet.log";
  ChildProcess fleet =
      Start({kCli, "fleet", "--scenario", kScenario, "--agents", "3", "--rate", "1", "--domain",
             "59", "--partition", UniquePartition("ctrlc"), "--out", (dir.path() / "out").string()},
            log);
  ASSERT_TRUE(
      WaitFor([&] { return AnnouncedPids(Slurp(log)).size() == 4; }, std::chrono::seconds(30)))
      << Slurp(log);
  const std::vector<pid_t> pids = AnnouncedPids(Slurp(log));
  for (const pid_t p : pids) EXPECT_EQ(kill(p, 0), 0) << "pid " << p << " not running";
  fleet.Signal(SIGINT);
  ASSERT_TRUE(WaitFor([&] { return fleet.Poll().has_value(); }, std::chrono::seconds(30)));
  EXPECT_EQ(*fleet.Poll(), 130) << Slurp(log);
  EXPECT_THAT(Slurp(log), HasSubstr("interrupted; stopping every process"));
  for (const pid_t p : pids) EXPECT_NE(kill(p, 0), 0) << "pid " << p << " still running";
}

TEST(FleetIntegrationTest, BadCommandLinesAndConfigsFailClearly) {
  const auto agents = testing::RunCommand({kCli, "fleet", "--scenario", kScenario, "--agents", "99",
                                           "--domain", "52", "--partition", "x"});
  EXPECT_EQ(agents.exit_code, 2);
  EXPECT_THAT(agents.err, HasSubstr("--agents: value 99 is outside [1, 14]"));
  testing::ScopedTempDir dir;
  const auto bad = dir.path() / "bad.txtpb";
  std::ofstream(bad) << "hex_side_m: 1.0\nno_such_key: 3\n";
  const auto merger = testing::RunCommand({kMerger, "--config", bad.string()});
  EXPECT_EQ(merger.exit_code, 2);
  EXPECT_THAT(merger.err, HasSubstr("bad.txtpb"));
  EXPECT_THAT(merger.err, HasSubstr("no_such_key"));
  const auto agent = testing::RunCommand({kAgent, "--rate", "-1", "--domain", "52"});
  EXPECT_EQ(agent.exit_code, 2);
  EXPECT_THAT(agent.err, HasSubstr("rate: value -1 must be finite and >= 0"));
  // An unsigned seed would take "-1" as 2^64 - 1 (CLI11's conversion).
  const auto seed = testing::RunCommand({kAgent, "--seed", "-1", "--domain", "52"});
  EXPECT_NE(seed.exit_code, 0);
  EXPECT_THAT(seed.err, HasSubstr("--seed: value -1 is not a seed"));
  // A state file that is not a state is an error, and is left as it was.
  const auto state_dir = dir.path() / "state";
  std::filesystem::create_directories(state_dir);
  std::ofstream(state_dir / "merger_state.pb") << "garbage";
  const auto restore = testing::RunCommand(
      {kMerger, "--state-dir", state_dir.string(), "--domain", "52", "--partition", "x"});
  EXPECT_EQ(restore.exit_code, 2);
  EXPECT_THAT(restore.err, HasSubstr("merger_state.pb"));
  EXPECT_EQ(Slurp(state_dir / "merger_state.pb"), "garbage");
}

TEST(FleetIntegrationTest, ALateMergerStillGetsEveryAgentsLatestMap) {
  testing::ScopedTempDir dir;
  constexpr std::uint32_t kDomain = 53;
  const std::string partition = UniquePartition("late");
  Bus bus(kDomain, partition);
  std::vector<ChildProcess> agents;
  for (int track : {1, 2}) agents.push_back(StartAgent(kDomain, partition, track, 0.0, dir.path()));
  // Both agents finish their tracks before any merger exists.
  ASSERT_TRUE(WaitFor(
      [&] {
        return Slurp(dir.path() / "agent1.log").find("at 100%") != std::string::npos &&
               Slurp(dir.path() / "agent2.log").find("at 100%") != std::string::npos;
      },
      std::chrono::seconds(60)));
  ASSERT_TRUE(bus.WaitFor([&] { return bus.status.size() == 2; }, std::chrono::seconds(10)));
  ChildProcess merger = StartMerger(kDomain, partition, dir.path(), "merger.log");
  ExpectAgentsSucceed(agents, dir.path(), bus);
  // The merger reported on each agent's last revision.
  for (const char* id : {"agent01", "agent02"}) {
    const std::uint64_t last = bus.status.at(id).second;
    EXPECT_TRUE(
        bus.WaitFor([&] { return bus.ReportFor(id, last) != nullptr; }, std::chrono::seconds(10)))
        << id << " revision " << last << "\n"
        << Slurp(dir.path() / "merger.log");
  }
  ASSERT_TRUE(bus.WaitFor([&] { return bus.merged.has_value(); }, std::chrono::seconds(10)));
  EXPECT_EQ(bus.merged->anchor_agent_id, "agent01");
  EXPECT_EQ(merger.Stop(), 0) << Slurp(dir.path() / "merger.log");
}

// The merged map after agents of tracks 4..6 ran to their end (anchor
// agent04; with the permissive matching, 6 merges onto 4 and 5 onto 6), with
// or without a merger killed by SIGKILL on the way.
std::string FleetRun(std::uint32_t domain, const std::string& name, bool kill_merger) {
  testing::ScopedTempDir dir;
  const std::string partition = UniquePartition(name);
  Bus bus(domain, partition);
  const auto state = dir.path() / "state";
  const std::string config = PermissiveConfig(dir.path()).string();
  constexpr const char* kAnchor = "agent04";
  std::optional<ChildProcess> merger =
      StartMerger(domain, partition, dir.path(), "merger.log", state, config, kAnchor);
  std::vector<ChildProcess> agents;
  for (int track : {4, 5, 6})
    agents.push_back(StartAgent(domain, partition, track, 10.0, dir.path()));
  if (kill_merger) {
    // Mid-run: after the merger has merged something and written its state.
    EXPECT_TRUE(bus.WaitFor([&] { return bus.merged.has_value(); }, std::chrono::seconds(30)));
    EXPECT_TRUE(WaitFor([&] { return std::filesystem::exists(state / "merger_state.pb"); },
                        std::chrono::seconds(10)));
    merger->Signal(SIGKILL);
    EXPECT_TRUE(WaitFor([&] { return merger->Poll().has_value(); }, std::chrono::seconds(5)));
    EXPECT_EQ(*merger->Poll(), 128 + SIGKILL);
    std::this_thread::sleep_for(std::chrono::milliseconds(500));
    merger = StartMerger(domain, partition, dir.path(), "merger2.log", state, config, kAnchor);
  }
  ExpectAgentsSucceed(agents, dir.path(), bus);
  // Every agent's last report is in; the merged map that follows them is final.
  bus.Poll();
  std::map<std::string, std::uint64_t> last;
  for (const auto& [id, s] : bus.status) last[id] = s.second;
  EXPECT_EQ(last.size(), 3u);
  EXPECT_TRUE(bus.WaitFor(
      [&] {
        for (const auto& [id, rev] : last) {
          if (bus.ReportFor(id, rev) == nullptr) return false;
        }
        return last.size() == 3;
      },
      std::chrono::seconds(10)))
      << [&] {
           std::string s;
           for (const auto& [id, rev] : last) {
             const auto it = bus.latest_report.find(id);
             s += id + " last " + std::to_string(rev) + " reported " +
                  (it == bus.latest_report.end() ? std::string("none")
                                                 : std::to_string(it->second.revision)) +
                  "\n";
           }
           return s + Slurp(dir.path() / (kill_merger ? "merger2.log" : "merger.log"));
         }();
  // The merger settles on the canonical map once the agents are quiet.
  EXPECT_TRUE(bus.WaitFor([&] { return bus.merged && !bus.merged->provisional; },
                          std::chrono::seconds(30)));
  EXPECT_EQ(merger->Stop(), 0);
  if (!bus.merged) {
    ADD_FAILURE() << "no merged map";
    return "";
  }
  if (kill_merger) {
    EXPECT_THAT(Slurp(dir.path() / "merger2.log"), HasSubstr("restored"));
  }
  EXPECT_GE(bus.merged->agents.size(), 2u) << "too little merged for the comparison to mean much";
  return Content(bus.merged->map);
}

TEST(FleetIntegrationTest, AMergerKilledAndRestartedEndsWithTheSameMergedMap) {
  const std::string uninterrupted = FleetRun(54, "whole", false);
  const std::string interrupted = FleetRun(55, "killed", true);
  ASSERT_FALSE(uninterrupted.empty());
  EXPECT_TRUE(interrupted == uninterrupted) << "merged maps differ (" << interrupted.size()
                                            << " and " << uninterrupted.size() << " bytes)";
}

class PublishedMapsTest : public ::testing::Test {
 protected:
  PublishedMapsTest() {
    std::mt19937 rng(11);
    world_ = testing::RandomWorldMap(rng, 8, 20.0, 4.0, 15.0, 1.0);
    a_from_world_ = testing::RandomRigid(rng, 50.0);
    b_from_world_ = testing::RandomRigid(rng, 50.0);
  }
  HybridMap A(std::uint64_t rev, double fraction) const {
    return testing::AgentView(world_, a_from_world_, "agent01", rev, fraction);
  }
  HybridMap B(std::uint64_t rev, double fraction) const {
    return testing::AgentView(world_, b_from_world_, "agent02", rev, fraction);
  }
  HybridMap world_;
  Rigid2d a_from_world_, b_from_world_;
};

TEST_F(PublishedMapsTest, DuplicatedAndReorderedRevisionsDoNotChangeTheResult) {
  testing::ScopedTempDir dir;
  constexpr std::uint32_t kDomain = 56;
  const std::string partition = UniquePartition("dups");
  Bus bus(kDomain, partition);
  ChildProcess merger = StartMerger(kDomain, partition, dir.path(), "merger.log");
  // As if only the latest revisions had ever been sent.
  proto::MergerConfig config;
  ASSERT_TRUE(ReadTextProtoFile(kMergerConfig, config));
  config.set_anchor_agent_id("agent01");
  const Result<MergerOptions> options = MergerOptionsFromProto(config, kMergerConfig);
  ASSERT_TRUE(options) << options.error();
  FleetMerger reference(*options);
  reference.Submit({A(2, 1.0), B(3, 0.9)});
  // Reordered and duplicated: a stale revision after a newer one, repeats.
  const std::vector<HybridMap> sequence = {B(1, 0.6), A(2, 1.0), A(1, 0.5), B(1, 0.6),
                                           A(2, 1.0), B(3, 0.9), B(2, 0.7)};
  for (const HybridMap& m : sequence) {
    bus.Publish(m);
    // Each on its own, so that KEEP_LAST 1 cannot fold them together.
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
  }
  ASSERT_TRUE(bus.WaitFor(
      [&] {
        return bus.ReportFor("agent02", 3) != nullptr && bus.merged && !bus.merged->provisional &&
               bus.merged->agents == reference.placement();
      },
      std::chrono::seconds(10)))
      << Slurp(dir.path() / "merger.log");
  EXPECT_EQ(bus.latest_report.at("agent01").revision, 2u);
  EXPECT_EQ(bus.latest_report.at("agent02").revision, 3u);
  EXPECT_TRUE(Content(bus.merged->map) == Content(reference.merged()));
  EXPECT_EQ(merger.Stop(), 0);
}

TEST_F(PublishedMapsTest, AMalformedSampleIsRejectedAndReportedWhileTheMergedMapStays) {
  testing::ScopedTempDir dir;
  constexpr std::uint32_t kDomain = 57;
  const std::string partition = UniquePartition("bad");
  Bus bus(kDomain, partition);
  ChildProcess merger = StartMerger(kDomain, partition, dir.path(), "merger.log");
  bus.Publish(A(1, 1.0));
  ASSERT_TRUE(bus.WaitFor([&] { return bus.merged.has_value(); }, std::chrono::seconds(10)))
      << Slurp(dir.path() / "merger.log");
  const std::string before = Content(bus.merged->map);
  const int merged_samples = bus.merged_samples;

  // NaN counters.
  const dds::IdlAgentMap good(A(2, 1.0));
  fleetmap_dds_AgentMap nan_sample = good.sample();
  std::vector<float> seen(nan_sample.hybrid_map.visibility.seen._buffer,
                          nan_sample.hybrid_map.visibility.seen._buffer +
                              nan_sample.hybrid_map.visibility.seen._length);
  seen[1] = std::nanf("");
  nan_sample.hybrid_map.visibility.seen._buffer = seen.data();
  bus.Publish(nan_sample);
  ASSERT_TRUE(bus.WaitFor([&] { return bus.ReportFor("agent01", 2) != nullptr; },
                          std::chrono::seconds(10)));
  const AlignmentReport* nan_report = bus.ReportFor("agent01", 2);
  EXPECT_EQ(nan_report->verdict, AgentVerdict::kInvalid);
  EXPECT_THAT(nan_report->reason, HasSubstr("nan"));
  EXPECT_THAT(nan_report->reason, HasSubstr("revision 1 stays merged"));

  // Arrays of different lengths.
  const dds::IdlAgentMap good3(A(3, 1.0));
  fleetmap_dds_AgentMap short_sample = good3.sample();
  short_sample.hybrid_map.visibility.r._length -= 1;
  bus.Publish(short_sample);
  ASSERT_TRUE(bus.WaitFor([&] { return bus.ReportFor("agent01", 3) != nullptr; },
                          std::chrono::seconds(10)));
  EXPECT_EQ(bus.ReportFor("agent01", 3)->verdict, AgentVerdict::kInvalid);
  EXPECT_THAT(bus.ReportFor("agent01", 3)->reason, HasSubstr("visibility.q/r/num_counters"));

  // Another hexagon size.
  HybridMap other = A(4, 1.0);
  other.visibility = VisibilityMap(2.0);
  other.visibility.Add({0, 0}, other.transmitters.front().id, 1.0, 0.0);
  bus.Publish(other);
  ASSERT_TRUE(bus.WaitFor([&] { return bus.ReportFor("agent01", 4) != nullptr; },
                          std::chrono::seconds(10)));
  EXPECT_THAT(bus.ReportFor("agent01", 4)->reason, HasSubstr("hex_side_m: value 2"));

  // Nothing merged changed: no new merged map, the old one as it was.
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  bus.Poll();
  EXPECT_EQ(bus.merged_samples, merged_samples);
  EXPECT_TRUE(Content(bus.merged->map) == before);
  EXPECT_THAT(Slurp(dir.path() / "merger.log"), HasSubstr("rejected"));
  // And a good revision after them is merged.
  bus.Publish(A(5, 1.0));
  EXPECT_TRUE(bus.WaitFor([&] { return bus.merged && bus.merged->agents.front().second == 5; },
                          std::chrono::seconds(10)));
  EXPECT_EQ(merger.Stop(), 0);
}

TEST(LargeMapTest, AMapOf100000CellsGoesThroughReliably) {
  testing::ScopedTempDir dir;
  constexpr std::uint32_t kDomain = 58;
  const std::string partition = UniquePartition("large");
  Bus bus(kDomain, partition);
  ChildProcess merger = StartMerger(kDomain, partition, dir.path(), "merger.log");
  std::mt19937 rng(5);
  const double radius = std::sqrt(100000 * 2.598 / 3.14159);
  HybridMap map = testing::RandomWorldMap(rng, 4, radius, radius / 3, radius, 1.0);
  map.agent_id = "agent01";
  map.revision = 1;
  ASSERT_GE(map.visibility.num_cells(), 99000u);
  bus.Publish(map);
  ASSERT_TRUE(
      bus.WaitFor([&] { return bus.ReportFor("agent01", 1) != nullptr; }, std::chrono::seconds(60)))
      << Slurp(dir.path() / "merger.log");
  EXPECT_EQ(bus.ReportFor("agent01", 1)->verdict, AgentVerdict::kAnchor);
  // And the merged map of as many cells comes back.
  ASSERT_TRUE(bus.WaitFor([&] { return bus.merged.has_value(); }, std::chrono::seconds(60)));
  EXPECT_EQ(bus.merged->map.visibility.num_cells(), map.visibility.num_cells());
  EXPECT_EQ(merger.Stop(), 0);
}

}  // namespace
}  // namespace fleetmap

// End-to-end benchmarks of the fleet on localhost (issue 4): a real
// fleetmap-merger process, and this process standing in for N agents (one
// DDS writer, one key per agent) and for a subscriber of the merged map.
//
// BM_Latency/cells/agents: the agents publish in turn at 1 Hz each (N updates
// per second overall; at least 10 per second); an iteration is one publication, timed from the
// write until the merged map that includes that revision arrives here. p50 and p99 over the
// iterations are reported as counters (milliseconds).
//
// BM_Throughput/cells/agents/offered: the agents publish new revisions in turn,
// `offered` per second in all, for 3 s; the counter is the number of distinct
// (agent, revision) alignment reports the merger produced per second (over
// the window and 1 s after it), i.e.
// updates it fully processed (KEEP_LAST 1 lets it skip revisions it is too
// slow for; those are not counted). merger_cpu_ms_per_update is the
// merger's CPU time (user + system, /proc) from the first write to its last
// report, per update processed: its own cost, less sensitive than the rate
// to what else runs on the same cores.
//
// BM_EncodeAgentMap/cells, BM_DecodeAgentMap/cells: no DDS traffic, only
// the conversions each side of a publication makes (transport/convert.h):
// an agent's map (cells in the order its SLAM made them) into the IDL
// sample, and a received sample back into a validated core map, as the
// merger does before it merges.
//
// Every agent maps the same synthetic world (core/simulation/synthetic_maps)
// in its own frame, so every update is matched and fused for real.
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <iterator>
#include <limits>
#include <memory>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <benchmark/benchmark.h>

#include "bench/merger_setup.h"
#include "core/io/text_proto.h"
#include "merger/merger_messages.h"
#include "tools/process/child_process.h"
#include "transport/topics.h"

namespace fleetmap {
namespace {

using Clock = std::chrono::steady_clock;

struct Fleet {
  std::filesystem::path dir;
  std::optional<ChildProcess> merger;
  std::unique_ptr<dds::Node> node;
  dds::Writer<fleetmap_dds_AgentMap> writer;
  dds::Reader<fleetmap_dds_MergedMap> merged_reader;
  dds::Reader<fleetmap_dds_AlignmentReport> report_reader;
  std::vector<std::unique_ptr<dds::IdlAgentMap>> samples;  // one per agent, encoded once
  std::vector<HybridMap> maps;
  std::uint64_t revision = 0;

  ~Fleet() {
    if (merger) merger->Stop();
    if (std::getenv("FLEETMAP_BENCH_MERGER_LOG") != nullptr) {
      std::cerr << "merger log kept: " << (dir / "merger.log").string() << "\n";
      return;
    }
    std::error_code ec;
    std::filesystem::remove_all(dir, ec);
  }
};

// The world (bench::WorldViews): a disc of about `cells` hexagons of side
// 1 m with 16 transmitters; agent a sees all of it from its own random frame.
std::unique_ptr<Fleet> StartFleet(benchmark::State& state, int cells, int agents) {
  static int run = 0;
  auto fleet = std::make_unique<Fleet>();
  const std::string partition = "bench-" + std::to_string(getpid()) + "-" + std::to_string(run++);
  fleet->dir = std::filesystem::temp_directory_path() / partition;
  std::filesystem::create_directories(fleet->dir);
  const auto config = fleet->dir / "merger.txtpb";
  // The shipped config/merger.txtpb (since 2026-12-18; before, the built-in
  // defaults), agent00 as the anchor and room for 10^5-cell maps of 50
  // agents; domain and partition come from the command line.
  proto::MergerConfig merger_config = bench::ShippedMergerConfig();
  merger_config.set_anchor_agent_id("agent00");
  merger_config.set_max_cells(10000000);
  std::ofstream(config) << PrintTextProto(merger_config);
  // FLEETMAP_BENCH_MERGER_LOG=debug logs the merger's time per batch (and
  // keeps its log).
  const char* log_level = std::getenv("FLEETMAP_BENCH_MERGER_LOG");
  auto merger = ChildProcess::Spawn(
      {FLEETMAP_MERGER_BIN, "--config", config.string(), "--domain", "77", "--partition", partition,
       "--log-level", log_level != nullptr ? log_level : "warn"},
      fleet->dir / "merger.log");
  if (!merger) {
    state.SkipWithError(merger.error().c_str());
    return nullptr;
  }
  fleet->merger = std::move(*merger);
  auto node = dds::Node::Open(77, partition);
  if (!node) {
    state.SkipWithError(node.error().c_str());
    return nullptr;
  }
  fleet->node = std::move(*node);
  for (Status s : {fleet->node->endpoints.Open(fleet->writer),
                   fleet->node->endpoints.Open(fleet->merged_reader),
                   fleet->node->endpoints.Open(fleet->report_reader)}) {
    if (!s) {
      state.SkipWithError(s.error().c_str());
      return nullptr;
    }
  }
  fleet->maps = bench::WorldViews(cells, agents);
  state.counters["cells"] = static_cast<double>(fleet->maps.front().visibility.num_cells());
  return fleet;
}

// Publishes agent a's map with the next revision; returns it. The agent's
// sample is encoded once, on its first publication, and later ones change
// only its revision: an agent encodes its map on its own machine
// (BM_EncodeAgentMap times that), and here the 20 agents' encoding would
// take a quarter of a core from the merger under test.
std::uint64_t Publish(Fleet& fleet, int a) {
  if (fleet.samples.size() <= static_cast<std::size_t>(a)) fleet.samples.resize(a + 1);
  std::unique_ptr<dds::IdlAgentMap>& encoded = fleet.samples[a];
  if (!encoded) encoded = std::make_unique<dds::IdlAgentMap>(fleet.maps[a]);
  fleetmap_dds_AgentMap sample = encoded->sample();  // shares the encoded arrays
  sample.hybrid_map.revision = ++fleet.revision;
  (void)fleet.writer.Write(sample);
  return sample.hybrid_map.revision;
}

// Waits until a merged map holding (agent, revision) arrives; false on timeout.
bool WaitMerged(Fleet& fleet, const std::string& agent, std::uint64_t revision,
                std::chrono::milliseconds timeout) {
  const auto deadline = Clock::now() + timeout;
  bool found = false;
  while (!found && Clock::now() < deadline) {
    (void)fleet.merged_reader.Take([&](const fleetmap_dds_MergedMap& s, const dds::SampleMeta& m) {
      if (!m.valid_data) return;
      for (std::uint32_t i = 0; i < s.agent_ids._length; ++i) {
        if (dds::IdlString(s.agent_ids._buffer[i]) == agent &&
            s.agent_revisions._buffer[i] >= revision) {
          found = true;
        }
      }
    });
    if (!found) std::this_thread::sleep_for(std::chrono::microseconds(200));
  }
  return found;
}

// StartFleet with range(0) cells and range(1) agents, every agent published
// once and merged before anything is timed; null (and the state skipped) on
// failure.
std::unique_ptr<Fleet> StartAlignedFleet(benchmark::State& state) {
  const int agents = static_cast<int>(state.range(1));
  auto fleet = StartFleet(state, static_cast<int>(state.range(0)), agents);
  if (!fleet) return nullptr;
  for (int a = 0; a < agents; ++a) {
    const std::uint64_t r = Publish(*fleet, a);
    if (!WaitMerged(*fleet, fleet->maps[a].agent_id, r, std::chrono::seconds(60))) {
      state.SkipWithError(("agent " + fleet->maps[a].agent_id + " never merged").c_str());
      return nullptr;
    }
  }
  return fleet;
}

// CPU seconds (user + system) a process has used so far, from
// /proc/PID/stat; 0 where it cannot be read.
double ProcessCpuSeconds(pid_t pid) {
  std::ifstream stat("/proc/" + std::to_string(pid) + "/stat");
  std::string text((std::istreambuf_iterator<char>(stat)), std::istreambuf_iterator<char>());
  // Fields after the command name in parentheses (which may hold spaces):
  // state is field 3, utime 14, stime 15.
  const std::size_t close = text.rfind(')');
  if (close == std::string::npos) return 0.0;
  std::istringstream rest(text.substr(close + 1));
  std::string field;
  double utime = 0.0, stime = 0.0;
  for (int f = 3; f <= 15 && rest >> field; ++f) {
    if (f == 14) utime = std::stod(field);
    if (f == 15) stime = std::stod(field);
  }
  return (utime + stime) / static_cast<double>(sysconf(_SC_CLK_TCK));
}

double Percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(p * static_cast<double>(v.size() - 1))];
}

void BM_Latency(benchmark::State& state) {
  const int agents = static_cast<int>(state.range(1));
  auto fleet = StartAlignedFleet(state);
  if (!fleet) return;
  // 1 Hz per agent; fewer than 10 agents publish faster (10 updates/s in
  // all) so that a case takes seconds.
  const auto period = std::chrono::duration<double>(std::min(0.1, 1.0 / agents));
  std::vector<double> latencies_ms;
  int a = 0;
  auto next = Clock::now();
  for (auto _ : state) {
    std::this_thread::sleep_until(next);
    next += std::chrono::duration_cast<Clock::duration>(period);
    const auto t0 = Clock::now();
    const std::uint64_t r = Publish(*fleet, a);
    const bool ok = WaitMerged(*fleet, fleet->maps[a].agent_id, r, std::chrono::seconds(10));
    const double s = std::chrono::duration<double>(Clock::now() - t0).count();
    if (!ok) {
      state.SkipWithError("no merged map within 10 s");
      return;
    }
    state.SetIterationTime(s);
    latencies_ms.push_back(1000.0 * s);
    a = (a + 1) % agents;
  }
  state.counters["p50_ms"] = Percentile(latencies_ms, 0.50);
  state.counters["p99_ms"] = Percentile(latencies_ms, 0.99);
  state.counters["agents"] = agents;
}

// BM_Throughput/cells/agents/offered: offers `offered` updates per second,
// paced (unpaced writers flood loopback and starve the merger of CPU on
// deserialization alone, which measures the host, not the merger), for 3 s;
// the rate is the number of those updates the merger reported on, over the
// time from the first write to the last such report (so a merger that keeps
// up shows the offered rate, one that falls behind its own).
constexpr int kWarmUpSeconds = 2;

void BM_Throughput(benchmark::State& state) {
  const int agents = static_cast<int>(state.range(1));
  const int offered_per_s = static_cast<int>(state.range(2));
  auto fleet = StartAlignedFleet(state);
  if (!fleet) return;
  std::set<std::pair<std::string, std::uint64_t>> processed;
  std::uint64_t first = 0;
  Clock::time_point last_new = Clock::now();
  double last_new_cpu_s = 0.0;  // the merger's CPU seconds then
  const auto take_reports = [&] {
    bool any = false;
    (void)fleet->report_reader.Take(
        [&](const fleetmap_dds_AlignmentReport& s, const dds::SampleMeta& m) {
          if (m.valid_data && s.revision >= first &&
              processed.emplace(dds::IdlString(s.agent_id), s.revision).second) {
            last_new = Clock::now();
            any = true;
          }
        });
    if (any) last_new_cpu_s = ProcessCpuSeconds(fleet->merger->pid());
  };
  double published = 0.0, window_s = 0.0, rate = 0.0, merger_cpu_s = 0.0;
  for (auto _ : state) {
    first = std::numeric_limits<std::uint64_t>::max();
    int a = 0;
    auto next = Clock::now();
    // Offers the load, paced, until `until`.
    const auto offer = [&](Clock::time_point until, bool counted) {
      while (Clock::now() < until) {
        std::this_thread::sleep_until(next);
        next += std::chrono::microseconds(1'000'000 / offered_per_s);
        Publish(*fleet, a);
        a = (a + 1) % agents;
        published += counted ? 1.0 : 0.0;
        take_reports();
      }
    };
    // A warm-up of the same load first, so that the window measures the
    // sustained rate (the merger's heap and batches in their steady state),
    // not the transition from idle.
    offer(Clock::now() + std::chrono::seconds(kWarmUpSeconds), false);
    processed.clear();
    first = fleet->revision + 1;
    const double cpu0 = ProcessCpuSeconds(fleet->merger->pid());
    const auto t0 = Clock::now();
    offer(t0 + std::chrono::seconds(3), true);
    window_s += std::chrono::duration<double>(Clock::now() - t0).count();
    // What was published in the window and processed by its end + 1 s.
    const auto drain = Clock::now() + std::chrono::seconds(1);
    while (Clock::now() < drain) {
      take_reports();
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    // The merger's CPU from the first write to its last report (not its
    // settling once maps stop).
    merger_cpu_s = last_new_cpu_s - cpu0;
    const double elapsed_s = std::chrono::duration<double>(last_new - t0).count();
    rate = static_cast<double>(processed.size()) / std::max(elapsed_s, 1e-9);
    state.SetIterationTime(std::chrono::duration<double>(Clock::now() - t0).count());
  }
  state.counters["updates_per_s"] = rate;
  // CPU per processed update: what the merger needs per update, less
  // sensitive than the rate to what else runs on the two cores.
  state.counters["merger_cpu_ms_per_update"] =
      processed.empty() ? 0.0 : 1000.0 * merger_cpu_s / static_cast<double>(processed.size());
  state.counters["published_per_s"] = published / std::max(window_s, 1e-9);
  state.counters["agents"] = agents;
}

HybridMap OneAgentMap(int cells) { return std::move(bench::WorldViews(cells, 1).front()); }

// Megabytes of the sample's arrays and transmitters: what CDR carries,
// less its headers and padding.
double SampleMegabytes(const fleetmap_dds_HybridMap& m) {
  const fleetmap_dds_VisibilityMap& v = m.visibility;
  std::size_t bytes = (v.q._length + v.r._length + v.num_counters._length) * sizeof(std::int32_t) +
                      v.transmitter_id._length * sizeof(*v.transmitter_id._buffer) +
                      (v.seen._length + v.not_seen._length) * sizeof(*v.seen._buffer);
  for (std::uint32_t i = 0; i < m.transmitters._length; ++i) {
    const fleetmap_dds_Transmitter& t = m.transmitters._buffer[i];
    bytes +=
        8 + 6 * sizeof(double) + 1 +
        (t.particle_x._length + t.particle_y._length + t.particle_weight._length) * sizeof(double);
  }
  return static_cast<double>(bytes) / 1e6;
}

void BM_EncodeAgentMap(benchmark::State& state) {
  const HybridMap map = OneAgentMap(static_cast<int>(state.range(0)));
  for (auto _ : state) {
    const dds::IdlAgentMap sample(map);
    benchmark::DoNotOptimize(sample.sample().hybrid_map.visibility.seen._buffer);
  }
  state.counters["cells"] = static_cast<double>(map.visibility.num_cells());
  state.counters["sample_mb"] = SampleMegabytes(dds::IdlAgentMap(map).sample().hybrid_map);
}

void BM_DecodeAgentMap(benchmark::State& state) {
  const HybridMap map = OneAgentMap(static_cast<int>(state.range(0)));
  const dds::IdlAgentMap sample(map);
  for (auto _ : state) {
    Result<HybridMap> back = dds::FromIdl(sample.sample().hybrid_map, map.agent_id);
    if (!back) state.SkipWithError(back.error().c_str());
    benchmark::DoNotOptimize(back);
  }
  state.counters["cells"] = static_cast<double>(map.visibility.num_cells());
}

void LatencyArgs(benchmark::internal::Benchmark* b) {
  for (const int agents : {1, 5, 20, 50}) b->Args({1000, agents});
  for (const int agents : {1, 5, 20, 50}) b->Args({10000, agents});
  // 10^5-cell maps (20 MB samples): 1 and 5 agents; 20 and 50 would take
  // minutes to align before anything is timed (one full match each).
  b->Args({100000, 1});
  b->Args({100000, 5});
}

BENCHMARK(BM_EncodeAgentMap)->Arg(1000)->Arg(10000)->Arg(100000)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_DecodeAgentMap)->Arg(1000)->Arg(10000)->Arg(100000)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Latency)
    ->Apply(LatencyArgs)
    ->UseManualTime()
    ->Iterations(30)
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Throughput)
    ->Args({1000, 20, 250})
    ->Args({1000, 20, 500})
    ->Args({10000, 20, 50})
    ->Args({10000, 20, 100})
    ->Args({10000, 20, 200})
    ->Args({10000, 20, 300})  // above the target: how much headroom
    ->Args({100000, 5, 20})   // 20 MB samples: the merger's capacity there
    ->UseManualTime()
    ->Iterations(1)
    ->Unit(benchmark::kSecond);

}  // namespace
}  // namespace fleetmap

// main(): bench/service_benchmark_main.cc.

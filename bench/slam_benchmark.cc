// One agent's Channel-SLAM run with the default options on tracks of the
// symmetric room, as a real-time factor (simulated seconds per second of
// computation; issue target: >= 20 on one core). Measurements are simulated
// once, outside the timing.
#include <benchmark/benchmark.h>

#include "core/scenario/scenario.h"
#include "core/simulation/measurement_simulator.h"
#include "core/slam/channel_slam.h"

namespace fleetmap::bench {
namespace {

void BM_ChannelSlamTrack(benchmark::State& state) {
  auto scenario = ReadScenarioFile(FLEETMAP_SOURCE_DIR "/config/scenarios/symmetric_room.txtpb");
  if (!scenario) {
    state.SkipWithError(scenario.error().c_str());
    return;
  }
  const ScenarioGeometry geometry(*scenario);
  const ScenarioTrack* track = scenario->FindTrack(static_cast<std::uint32_t>(state.range(0)));
  SimulationOptions sim;
  sim.seed = 5;
  const SimulatedRun run = SimulateTrack(geometry, *track, sim);
  const double simulated_s = run.truth.back().time_s;
  for (auto _ : state) {
    ChannelSlam slam(ChannelSlamOptions{});
    for (const MeasurementEpoch& m : run.measurements) slam.Process(m);
    benchmark::DoNotOptimize(slam.MeanPosition());
  }
  state.counters["simulated_s"] = simulated_s;
  // Real-time factor: simulated seconds per second of computation.
  state.counters["realtime_factor"] =
      benchmark::Counter(simulated_s, benchmark::Counter::kIsIterationInvariantRate);
}

// Tracks 1 (straight, 14 s), 4 (loop, 24 s), 10 (diamond, 39 s), 12 (around
// the box, all 7 transmitters, 25.5 s).
BENCHMARK(BM_ChannelSlamTrack)->Arg(1)->Arg(4)->Arg(10)->Arg(12)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace fleetmap::bench

BENCHMARK_MAIN();

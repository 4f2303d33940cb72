// One agent's Channel-SLAM run with the default options on tracks of the
// symmetric room, as a real-time factor (simulated seconds per second of
// computation; issue target: >= 20 on one core). The second argument picks
// the options: 0 the defaults (regularized resampling 0.5, 100 particles
// per new transmitter, counting before a transmitter's first sighting; all
// three since 2026-12-24); 1 the first defaults, until 2026-12-24 (no
// regularization, 200 particles, no counting before the first sighting); 2
// the defaults without count_before_first_sighting (docs/method.md,
// "Counting visibility"; the defaults of 2026-12-24, evening, to late); 3
// the defaults with transmitter_particles_per_m = 30 (docs/slam.md,
// "Initialization"); 4 the defaults with 200 particles per new transmitter.
// All are measured over the same stretch of time, to be compared as ratios.
// Measurements are simulated once, outside the timing.
// Each iteration runs the filter with kFilterSeeds seeds: its cost depends
// on the random draws (how fast transmitter clouds converge and are
// thinned), by up to 2x between seeds, so one seed would measure its luck as
// much as the code.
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
  constexpr int kFilterSeeds = 8;
  const double simulated_s = run.truth.back().time_s;
  for (auto _ : state) {
    for (int seed = 1; seed <= kFilterSeeds; ++seed) {
      ChannelSlamOptions options;
      options.seed = static_cast<std::uint64_t>(seed);
      if (state.range(1) == 1) options.regularization = 0.0;
      if (state.range(1) == 1 || state.range(1) == 4) options.transmitter_particles = 200;
      if (state.range(1) == 1 || state.range(1) == 2) options.count_before_first_sighting = false;
      if (state.range(1) == 3) options.transmitter_particles_per_m = 30.0;
      ChannelSlam slam(options);
      for (const MeasurementEpoch& m : run.measurements) slam.Process(m);
      benchmark::DoNotOptimize(slam.MeanPosition());
    }
  }
  state.counters["simulated_s"] = simulated_s;
  state.counters["filter_seeds"] = kFilterSeeds;
  state.counters["variant"] = static_cast<double>(state.range(1));
  // Real-time factor: simulated seconds per second of computation.
  state.counters["realtime_factor"] =
      benchmark::Counter(kFilterSeeds * simulated_s, benchmark::Counter::kIsIterationInvariantRate);
}

// Tracks 1 (straight, 14 s), 4 (loop, 24 s), 10 (diamond, 39 s), 12 (around
// the box, all 7 transmitters, 25.5 s); each with the five variants.
BENCHMARK(BM_ChannelSlamTrack)
    ->ArgNames({"track", "variant"})
    ->ArgsProduct({{1, 4, 10, 12}, {0, 1, 2, 3, 4}})
    ->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace fleetmap::bench

BENCHMARK_MAIN();

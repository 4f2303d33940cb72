// Loopy BP of the GNSS SNR mapper (issue 5) at the paper's and the patent's
// problem sizes, with the benchmark's own block city: blocks of 3 x 3 cells
// of 5 m with 2-cell streets, 1-6 cells tall, receivers on the open cells,
// 33 satellites per epoch with SNR 44 dB on clear and 26 dB on blocked true
// rays. The scene, the particles and the readings are made before timing;
// timed are what the mapper does with them (RunGnssMapper): the rays of every
// particle (TraceFactorRays) and RunLoopyBp (graph construction and a fixed
// 60 iterations, R_th 0).
//  - BM_PaperSize/threads: 2,000 fixes x 33 = 66,000 readings, K = 30,
//    a 500 x 350 x 30 m grid (42,000 cells): the paper's 6.5e4 readings,
//    4.2e4 cells, K = 30, 60 iterations (13 minutes in MATLAB). SLAM.
//  - BM_PatentMappingOnly/threads: 3,730 fixes x 33 = 123,000 rays, one per
//    reading (positions held), a 1,000 x 800 x 30 m grid (192,000 cells):
//    the patent's 1.23e5 rays and 1.93e5 cells (320 s in MATLAB).
//  - BM_PatentMappingOnlyWithPriors/threads: the same with both map priors
//    beyond the paper on (--prior-top 0.48 --coupling 0.5: ApplyMapPriors,
//    timed, puts a prior on all 192,000 cells and a Potts factor on every
//    pair of face neighbours some ray reaches), against the row above run in
//    the same process for the ratio.
// Counters: trace_s, graph_s (from RunLoopyBp's call to its first beliefs),
// and edges_per_s_per_core: ray-cell incidences handled per second over all
// iterations, divided by the threads.
#include <chrono>
#include <optional>
#include <random>
#include <vector>

#include <absl/container/flat_hash_set.h>
#include <benchmark/benchmark.h>

#include "core/occupancy/gnss_mapper.h"
#include "core/occupancy/loopy_bp.h"
#include "core/occupancy/particles.h"
#include "core/occupancy/snr_model.h"
#include "core/occupancy/voxel_grid.h"

namespace fleetmap::occupancy {
namespace {

struct Problem {
  VoxelGrid grid;
  std::vector<int> k;
  std::vector<std::vector<Eigen::Vector3d>> particles;
  std::vector<Eigen::Vector3d> directions;
  std::vector<SnrFactor> factors;  // rays not traced yet
};

Problem Make(int nx, int ny, int epochs, int satellites, int particles) {
  Problem p{VoxelGrid(Eigen::Vector3d::Zero(), 5.0, nx, ny, 6), {}, {}, {}, {}};
  const VoxelGrid& grid = p.grid;
  std::mt19937 rng(21);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  absl::flat_hash_set<std::int64_t> occupied;
  std::vector<Eigen::Vector2i> open;
  for (int y = 0; y < grid.ny(); ++y) {
    for (int x = 0; x < grid.nx(); ++x) {
      const bool building = x % 5 < 3 && y % 5 < 3;
      if (!building) {
        open.emplace_back(x, y);
        continue;
      }
      const int height = 1 + static_cast<int>(u(rng) * 6.0);
      for (int z = 0; z < height; ++z) occupied.insert(grid.Index(x, y, z));
    }
  }
  std::vector<std::pair<double, double>> sats;
  for (int s = 0; s < satellites; ++s) sats.emplace_back(10.0 + 70.0 * u(rng), 360.0 * u(rng));
  std::vector<std::int64_t> cells;
  for (int t = 0; t < epochs; ++t) {
    const Eigen::Vector2i c =
        open[static_cast<std::size_t>(u(rng) * static_cast<double>(open.size()))];
    const Eigen::Vector3d truth((c.x() + u(rng)) * 5.0, (c.y() + u(rng)) * 5.0, 1.5);
    p.particles.push_back(
        particles == 1
            ? std::vector<Eigen::Vector3d>{truth}
            : SobolGaussianParticles(truth, Eigen::Matrix2d::Identity() * 9.0, particles));
    p.k.push_back(particles);
    for (const auto& [el, az] : sats) {
      const Eigen::Vector3d d = SatelliteDirection(el, az);
      cells.clear();
      grid.TraceRay(truth, d, cells);
      bool clear = true;
      for (const std::int64_t i : cells) clear = clear && !occupied.contains(i);
      const SnrLikelihood lik = EvaluateSnr(clear ? 44.0 : 26.0, 45.0, SnrModelOptions{});
      p.factors.push_back({t, lik.los, lik.nlos, {}, {}});
      p.directions.push_back(d);
    }
  }
  return p;
}

struct Priors {
  std::optional<double> prior_top;
  double coupling = 0.0;
};

void Run(benchmark::State& state, Problem& p, bool update_positions, const Priors& priors = {}) {
  const int threads = static_cast<int>(state.range(0));
  LoopyBpOptions options;
  options.max_iterations = 60;
  options.residual_threshold = 0.0;
  options.update_positions = update_positions;
  options.num_threads = threads;
  std::chrono::steady_clock::time_point start;
  double trace_s = 0.0, graph_s = 0.0;
  options.on_iteration = [&](int iteration, double) {
    if (iteration == 0) {
      graph_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    }
  };
  LoopyBpResult r;
  for (auto _ : state) {
    state.PauseTiming();
    for (SnrFactor& f : p.factors) {
      std::vector<std::int64_t>().swap(f.cells);
      std::vector<std::uint32_t>().swap(f.ray_end);
    }
    state.ResumeTiming();
    const auto t0 = std::chrono::steady_clock::now();
    TraceFactorRays(p.grid, p.particles, p.directions, p.factors, threads);
    if (priors.prior_top || priors.coupling > 0.0) {
      options.prior_map.clear();
      options.neighbour_pairs.clear();
      options.neighbour_coupling = priors.coupling;
      ApplyMapPriors(p.grid, priors.prior_top, options);
    }
    start = std::chrono::steady_clock::now();
    trace_s = std::chrono::duration<double>(start - t0).count();
    r = RunLoopyBp(p.k, p.factors, options);
    benchmark::DoNotOptimize(r.p_occupied.data());
  }
  state.counters["threads"] = threads;
  state.counters["readings"] = static_cast<double>(p.factors.size());
  state.counters["grid_cells"] = static_cast<double>(p.grid.num_cells());
  state.counters["observed_cells"] = static_cast<double>(r.cells.size());
  state.counters["ray_cells"] = static_cast<double>(r.num_ray_cells);
  state.counters["edges"] = static_cast<double>(r.num_edges);
  state.counters["trace_s"] = trace_s;
  state.counters["graph_s"] = graph_s;
  state.counters["edges_per_s_per_core"] =
      benchmark::Counter(static_cast<double>(r.num_ray_cells) * r.iterations *
                             static_cast<double>(state.iterations()) / threads,
                         benchmark::Counter::kIsRate);
}

void BM_PaperSize(benchmark::State& state) {
  static Problem p = Make(100, 70, 2000, 33, 30);
  Run(state, p, /*update_positions=*/true);
}

void BM_PatentMappingOnly(benchmark::State& state) {
  static Problem p = Make(200, 160, 3730, 33, 1);
  Run(state, p, /*update_positions=*/false);
}

void BM_PatentMappingOnlyWithPriors(benchmark::State& state) {
  static Problem p = Make(200, 160, 3730, 33, 1);
  Run(state, p, /*update_positions=*/false, Priors{0.48, 0.5});
}

BENCHMARK(BM_PaperSize)->Arg(1)->Arg(2)->Unit(benchmark::kSecond)->Iterations(1)->UseRealTime();
BENCHMARK(BM_PatentMappingOnly)
    ->Arg(1)
    ->Arg(2)
    ->Unit(benchmark::kSecond)
    ->Iterations(1)
    ->UseRealTime();
BENCHMARK(BM_PatentMappingOnlyWithPriors)
    ->Arg(1)
    ->Arg(2)
    ->Unit(benchmark::kSecond)
    ->Iterations(1)
    ->UseRealTime();

}  // namespace
}  // namespace fleetmap::occupancy

BENCHMARK_MAIN();

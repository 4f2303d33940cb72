// Loopy BP of the GNSS SNR mapper (issue 5) at the paper's problem size:
// about 6.5e4 SNR readings, 4.2e4 cells of 5 m up to 30 m, K = 30 particles
// per fix, 60 iterations (13 minutes in MATLAB, paper 001, III). Until the
// simulated city exists (docs/gnss.md) the scene is the benchmark's own:
// random blocks on a 5 m grid over 350 x 200 m, receivers on the open cells,
// 32 satellites per epoch with SNR 44 dB on clear and 26 dB on blocked true
// rays. BM_Build: ray tracing and factors; BM_Solve: RunLoopyBp with a fixed
// 60 iterations (R_th 0). Counter edges_per_s: ray-cell incidences handled
// per second over all iterations, on one core.
#include <random>
#include <vector>

#include <absl/container/flat_hash_set.h>
#include <benchmark/benchmark.h>

#include "core/occupancy/loopy_bp.h"
#include "core/occupancy/particles.h"
#include "core/occupancy/snr_model.h"
#include "core/occupancy/voxel_grid.h"

namespace fleetmap::occupancy {
namespace {

struct Problem {
  std::vector<int> k;
  std::vector<SnrFactor> factors;
  std::size_t cells = 0;
};

Problem Build(int epochs, int satellites, int particles) {
  const VoxelGrid grid(Eigen::Vector3d::Zero(), 5.0, 70, 40, 6);  // 42,000 cells
  std::mt19937 rng(21);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  absl::flat_hash_set<std::int64_t> occupied;
  std::vector<Eigen::Vector2i> open;
  for (int y = 0; y < grid.ny(); ++y) {
    for (int x = 0; x < grid.nx(); ++x) {
      // Blocks of 3 x 3 cells with 2-cell streets between them.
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
  Problem p;
  std::vector<std::int64_t> cells;
  for (int t = 0; t < epochs; ++t) {
    const Eigen::Vector2i c =
        open[static_cast<std::size_t>(u(rng) * static_cast<double>(open.size()))];
    const Eigen::Vector3d truth((c.x() + u(rng)) * 5.0, (c.y() + u(rng)) * 5.0, 1.5);
    const std::vector<Eigen::Vector3d> xs =
        SobolGaussianParticles(truth, Eigen::Matrix2d::Identity() * 9.0, particles);
    for (const auto& [el, az] : sats) {
      const Eigen::Vector3d d = SatelliteDirection(el, az);
      cells.clear();
      grid.TraceRay(truth, d, cells);
      bool clear = true;
      for (const std::int64_t i : cells) clear = clear && !occupied.contains(i);
      const SnrLikelihood lik = EvaluateSnr(clear ? 44.0 : 26.0, 45.0, SnrModelOptions{});
      SnrFactor f{t, lik.los, lik.nlos, {}};
      f.rays.resize(xs.size());
      for (std::size_t k = 0; k < xs.size(); ++k) grid.TraceRay(xs[k], d, f.rays[k]);
      p.factors.push_back(std::move(f));
    }
    p.k.push_back(particles);
  }
  p.cells = static_cast<std::size_t>(grid.num_cells());
  return p;
}

// The paper's size: 2,000 epochs x 32.5 satellites = 6.5e4 readings.
constexpr int kEpochs = 2000, kSatellites = 33, kParticles = 30;

void BM_Build(benchmark::State& state) {
  for (auto _ : state) {
    Problem p = Build(kEpochs, kSatellites, kParticles);
    benchmark::DoNotOptimize(p.factors.data());
    state.counters["readings"] = static_cast<double>(p.factors.size());
  }
}

void BM_Solve(benchmark::State& state) {
  const Problem p = Build(kEpochs, kSatellites, kParticles);
  LoopyBpOptions options;
  options.max_iterations = 60;
  options.residual_threshold = 0.0;
  LoopyBpResult r;
  for (auto _ : state) {
    r = RunLoopyBp(p.k, p.factors, options);
    benchmark::DoNotOptimize(r.p_occupied.data());
  }
  state.counters["readings"] = static_cast<double>(p.factors.size());
  state.counters["observed_cells"] = static_cast<double>(r.cells.size());
  state.counters["ray_cells"] = static_cast<double>(r.num_ray_cells);
  state.counters["edges_per_s"] = benchmark::Counter(
      static_cast<double>(r.num_ray_cells) * r.iterations * static_cast<double>(state.iterations()),
      benchmark::Counter::kIsRate);
}

BENCHMARK(BM_Build)->Unit(benchmark::kSecond)->Iterations(1);
BENCHMARK(BM_Solve)->Unit(benchmark::kSecond)->Iterations(1);

}  // namespace
}  // namespace fleetmap::occupancy

BENCHMARK_MAIN();

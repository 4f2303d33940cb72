// Ray tracing of the GNSS SNR mapper (issue 5): fleetmap's VoxelGrid::TraceRay
// (3-D DDA, Amanatides and Woo) against OctoMap's OcTree::computeRayKeys on
// the same rays in the same run. The rays: from receivers 1.5 m above ground
// at random places of a 500 x 500 m area, towards satellites at elevation
// 10-80 degrees and any azimuth, through a 30 m tall grid of 5 m cells (the
// paper's map), until they leave it; OctoMap gets each ray's origin and its
// exit point. Counter voxel_steps_per_s: cells visited per second.
#include <octomap/OcTree.h>

#include <random>
#include <vector>

#include <benchmark/benchmark.h>

#include "core/occupancy/voxel_grid.h"

namespace fleetmap::occupancy {
namespace {

struct Rays {
  VoxelGrid grid{Eigen::Vector3d(-250.0, -250.0, 0.0), 5.0, 100, 100, 6};
  std::vector<Eigen::Vector3d> from, direction, to;
};

const Rays& TestRays() {
  static const Rays* rays = [] {
    auto* r = new Rays;
    std::mt19937 rng(12);
    std::uniform_real_distribution<double> xy(-249.0, 249.0), el(10.0, 80.0), az(0.0, 360.0);
    std::vector<std::int64_t> cells;
    for (int i = 0; i < 20000; ++i) {
      const Eigen::Vector3d p(xy(rng), xy(rng), 1.5);
      const Eigen::Vector3d d = SatelliteDirection(el(rng), az(rng));
      // The exit point: where the slab test says the ray leaves the box.
      double t_exit = 1e9;
      const Eigen::Vector3d lo = r->grid.origin();
      const Eigen::Vector3d hi = lo + Eigen::Vector3d(500.0, 500.0, 30.0);
      for (int a = 0; a < 3; ++a) {
        if (d[a] > 0.0) t_exit = std::min(t_exit, (hi[a] - p[a]) / d[a]);
        if (d[a] < 0.0) t_exit = std::min(t_exit, (lo[a] - p[a]) / d[a]);
      }
      r->from.push_back(p);
      r->direction.push_back(d);
      r->to.push_back(p + (t_exit - 1e-6) * d);
    }
    return r;
  }();
  return *rays;
}

void BM_FleetmapTraceRay(benchmark::State& state) {
  const Rays& rays = TestRays();
  std::vector<std::int64_t> cells;
  cells.reserve(256);
  std::int64_t steps = 0;
  for (auto _ : state) {
    for (std::size_t i = 0; i < rays.from.size(); ++i) {
      cells.clear();
      steps +=
          static_cast<std::int64_t>(rays.grid.TraceRay(rays.from[i], rays.direction[i], cells));
      benchmark::DoNotOptimize(cells.data());
    }
  }
  state.counters["voxel_steps_per_s"] =
      benchmark::Counter(static_cast<double>(steps), benchmark::Counter::kIsRate);
  state.counters["steps_per_ray"] =
      static_cast<double>(steps) / static_cast<double>(state.iterations() * rays.from.size());
}

void BM_OctomapComputeRayKeys(benchmark::State& state) {
  const Rays& rays = TestRays();
  octomap::OcTree tree(5.0);
  octomap::KeyRay keys;
  std::int64_t steps = 0;
  for (auto _ : state) {
    for (std::size_t i = 0; i < rays.from.size(); ++i) {
      const Eigen::Vector3d& a = rays.from[i];
      const Eigen::Vector3d& b = rays.to[i];
      tree.computeRayKeys(octomap::point3d(static_cast<float>(a.x()), static_cast<float>(a.y()),
                                           static_cast<float>(a.z())),
                          octomap::point3d(static_cast<float>(b.x()), static_cast<float>(b.y()),
                                           static_cast<float>(b.z())),
                          keys);
      // computeRayKeys leaves out the end cell; count it as visited.
      steps += static_cast<std::int64_t>(keys.size()) + 1;
      benchmark::DoNotOptimize(keys.begin());
    }
  }
  state.counters["voxel_steps_per_s"] =
      benchmark::Counter(static_cast<double>(steps), benchmark::Counter::kIsRate);
  state.counters["steps_per_ray"] =
      static_cast<double>(steps) / static_cast<double>(state.iterations() * rays.from.size());
}

BENCHMARK(BM_FleetmapTraceRay)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_OctomapComputeRayKeys)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace fleetmap::occupancy

BENCHMARK_MAIN();

// Check-stage time per candidate against N_hex (issue: 10^2 ... 10^5 cells,
// 8 transmitters): fleetmap's fused evaluator, the plain hash-map transform
// followed by the comparison, and the thesis' nested loops (4.3.2) as the
// baseline. Results and the command: docs/BENCHMARKS.md.
#include <cmath>
#include <numbers>
#include <random>
#include <vector>

#include <benchmark/benchmark.h>

#include "bench/thesis_check_stage.h"
#include "core/map/hybrid_map.h"
#include "core/matching/check_stage.h"
#include "core/matching/matching_options.h"
#include "core/visibility/mismatch_evaluator.h"
#include "core/visibility/ray_inference.h"
#include "core/visibility/visibility_metric.h"

namespace fleetmap::bench {
namespace {

constexpr int kTransmitters = 8;
constexpr double kSide = 1.0;
constexpr double kHThreshold = 0.4;

// A compact user map of n cells (a hexagonal disc around the origin) with
// counters for 8 transmitters, and a prior map that is the same area seen
// from another frame, so that almost every prior cell is common.
struct Scenario {
  explicit Scenario(int n) : user(kSide), prior(kSide) {
    std::mt19937 rng(static_cast<unsigned>(n));
    std::uniform_int_distribution<int> count(0, 3);
    for (int ring = 0; static_cast<int>(user.num_cells()) < n; ++ring) {
      for (int q = -ring; q <= ring && static_cast<int>(user.num_cells()) < n; ++q) {
        for (int r = std::max(-ring, -q - ring); r <= std::min(ring, -q + ring); ++r) {
          if (HexGrid::Distance({0, 0}, {q, r}) != ring) continue;
          if (static_cast<int>(user.num_cells()) >= n) break;
          for (TransmitterId id = 0; id < kTransmitters; ++id) {
            user.Add({q, r}, id, count(rng), count(rng));
          }
        }
      }
    }
    prior_from_user = Rigid2d(0.7, Eigen::Vector2d(123.4, -56.7));
    const VisibilityMap moved = TransformVisibilityMap(user, prior_from_user);
    for (const auto& cell : moved.cells()) {
      for (const TxCounters& t : cell.counters)
        prior.Add(cell.cell, t.id + 100, t.seen, t.not_seen);
    }
    for (TransmitterId id = 0; id < kTransmitters; ++id) associations.push_back({id, id + 100});
    // A few candidate transforms near the true one, as a candidate list has.
    for (int k = 0; k < 8; ++k) {
      candidates.push_back(Rigid2d(0.01 * k, Eigen::Vector2d(0.3 * k, -0.2 * k)) *
                           prior_from_user.inverse());
    }
  }
  VisibilityMap user;
  VisibilityMap prior;
  Rigid2d prior_from_user;
  std::vector<Association> associations;
  std::vector<Rigid2d> candidates;
};

void SetCounters(benchmark::State& state, const Scenario& s) {
  state.counters["N_hex"] = static_cast<double>(s.user.num_cells());
  state.SetItemsProcessed(state.iterations());  // items = candidates checked
}

// One candidate with the fused evaluator (the maps compiled once per match,
// amortized over the candidate list; the one-off cost is BM_EvaluatorSetup).
void BM_CheckStageFleetmap(benchmark::State& state) {
  const Scenario s(static_cast<int>(state.range(0)));
  VisibilityMismatchEvaluator evaluator(s.user, s.prior, kHThreshold);
  std::size_t k = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(
        evaluator.Evaluate(s.candidates[k++ % s.candidates.size()], s.associations));
  }
  SetCounters(state, s);
}

void BM_EvaluatorSetup(benchmark::State& state) {
  const Scenario s(static_cast<int>(state.range(0)));
  for (auto _ : state) {
    VisibilityMismatchEvaluator evaluator(s.user, s.prior, kHThreshold);
    benchmark::DoNotOptimize(&evaluator);
  }
  SetCounters(state, s);
}

// One candidate as transform (hash map) then compare, without fusion.
void BM_CheckStageTransformThenCompare(benchmark::State& state) {
  const Scenario s(static_cast<int>(state.range(0)));
  std::size_t k = 0;
  for (auto _ : state) {
    const VisibilityMap moved =
        TransformVisibilityMap(s.prior, s.candidates[k++ % s.candidates.size()]);
    benchmark::DoNotOptimize(ComputeVisibilityMismatch(s.user, moved, s.associations, kHThreshold));
  }
  SetCounters(state, s);
}

// One candidate with the prior moved by area (MatchingOptions::
// area_weighted_move: AreaWeightedMove, then the direct comparison): what
// the option costs against BM_CheckStageTransformThenCompare.
void BM_CheckStageAreaWeighted(benchmark::State& state) {
  const Scenario s(static_cast<int>(state.range(0)));
  std::size_t k = 0;
  for (auto _ : state) {
    const VisibilityMap moved = AreaWeightedMove(s.prior, s.candidates[k++ % s.candidates.size()]);
    benchmark::DoNotOptimize(ComputeVisibilityMismatch(s.user, moved, s.associations, kHThreshold));
  }
  SetCounters(state, s);
}

// The Scenario's maps as hybrid maps with their 8 transmitters on a circle
// of 10 m about the user map's origin (the prior's moved with it), for the
// rays of MatchingOptions::ray_reach_m.
struct RayScenario {
  // variant 0: both halves of the rays; 1: ray_once_per_visit; 2:
  // ray_not_seen_only (config/matching-rays.txtpb's); 3: ray_not_seen_only
  // at 3 m with min_observed_common_cells 3
  // (config/matching-rays-observed.txtpb's).
  explicit RayScenario(int n, int variant = 0) : s(n) {
    user.visibility = s.user;
    prior.visibility = s.prior;
    for (TransmitterId id = 0; id < kTransmitters; ++id) {
      const double a = 2.0 * std::numbers::pi * id / kTransmitters;
      Transmitter t;
      t.id = id;
      t.position = {10.0 * std::cos(a), 10.0 * std::sin(a)};
      t.covariance = Eigen::Matrix2d::Identity() * 0.01;
      user.transmitters.push_back(t);
      t.id = id + 100;
      t.position = s.prior_from_user * t.position;
      prior.transmitters.push_back(t);
    }
    options.ray_reach_m = variant == 3 ? 3.0 : 2.0;
    options.ray_once_per_visit = variant == 1;
    options.ray_not_seen_only = variant >= 2;
    if (variant == 3) options.min_observed_common_cells = 3;
  }
  Scenario s;
  HybridMap user, prior;
  MatchingOptions options;
};

// One candidate with visibility inferred along rays (ray_reach_m 2) as
// MismatchMeter measures it: variants 0 (both halves), 2 (the not-seen
// half alone) and 3 (that half at 3 m, an observed overlap of 3) on the
// fused evaluator's ray tables, against
// BM_CheckStageFleetmap without rays and BM_CheckStageRaysDirect; variant 1
// (the prior's visits moved too, each compared once) by the direct metric,
// against BM_CheckStageTransformThenCompare.
void BM_CheckStageRays(benchmark::State& state) {
  const RayScenario r(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)));
  MismatchMeter meter(r.user, r.prior, r.options);
  std::size_t k = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(
        meter.Evaluate(r.s.candidates[k++ % r.s.candidates.size()], r.s.associations));
  }
  SetCounters(state, r.s);
}

// The same rays by the direct metric, as MismatchMeter measured them until
// its fused evaluator learnt them (2026-12-25): the prior and its inferred
// counters moved, each side completed where the other observed, then the
// direct comparison; the baseline of BM_CheckStageRays' variants 0 and 2.
void BM_CheckStageRaysDirect(benchmark::State& state) {
  const RayScenario r(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)));
  const RayInferenceOptions rays = RayOptions(r.options);
  const VisibilityMap user_inferred = RayInference(r.user.visibility, r.user.transmitters, rays);
  const VisibilityMap prior_inferred = RayInference(r.prior.visibility, r.prior.transmitters, rays);
  const std::vector<Association>& pairs = r.s.associations;
  std::size_t k = 0;
  for (auto _ : state) {
    const Rigid2d& user_from_prior = r.s.candidates[k++ % r.s.candidates.size()];
    const VisibilityMap moved = TransformVisibilityMap(r.prior.visibility, user_from_prior);
    benchmark::DoNotOptimize(ComputeVisibilityMismatch(
        WithInferredWhereOtherObserved(r.user.visibility, user_inferred, moved, pairs, true),
        WithInferredWhereOtherObserved(moved,
                                       TransformVisibilityMap(prior_inferred, user_from_prior),
                                       r.user.visibility, pairs, false),
        pairs, kHThreshold));
  }
  SetCounters(state, r.s);
}

// The rays' one-off cost per pair of maps: RayInference of both maps and,
// but for variant 1, the fused evaluator's ray tables (in MismatchMeter's
// constructor). Second argument: the RayScenario variant.
void BM_RayInferenceSetup(benchmark::State& state) {
  const RayScenario r(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)));
  for (auto _ : state) {
    MismatchMeter meter(r.user, r.prior, r.options);
    benchmark::DoNotOptimize(&meter);
  }
  SetCounters(state, r.s);
}

// One candidate with the thesis' nested loops (4.3.2): the baseline.
void BM_CheckStageThesisBaseline(benchmark::State& state) {
  const Scenario s(static_cast<int>(state.range(0)));
  const ListHexMap user = ToList(s.user);
  const ListHexMap prior = ToList(s.prior);
  std::size_t k = 0;
  for (auto _ : state) {
    const ListHexMap moved =
        ThesisTransform(prior, s.user.grid(), s.candidates[k++ % s.candidates.size()]);
    benchmark::DoNotOptimize(ThesisCompare(user, moved, s.associations, kHThreshold));
  }
  SetCounters(state, s);
}

// Building a visibility map of 10^5 cells x 32 transmitters (the size the
// issue asks to fit comfortably), with its memory as a counter.
void BM_BuildLargeVisibilityMap(benchmark::State& state) {
  std::size_t bytes = 0;
  for (auto _ : state) {
    VisibilityMap map(0.5);
    map.Reserve(100000);
    for (int i = 0; i < 100000; ++i) {
      const HexCell cell{i % 400 - 200, i / 400 - 125};
      for (TransmitterId id = 0; id < 32; ++id) map.Add(cell, id, 1.0, 0.0);
    }
    bytes = map.ApproximateMemoryBytes();
    benchmark::DoNotOptimize(map.num_cells());
  }
  state.counters["MiB"] = static_cast<double>(bytes) / (1 << 20);
}
BENCHMARK(BM_BuildLargeVisibilityMap)->Unit(benchmark::kMillisecond);

BENCHMARK(BM_CheckStageFleetmap)
    ->Arg(100)
    ->Arg(1000)
    ->Arg(10000)
    ->Arg(30000)
    ->Arg(100000)
    ->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_EvaluatorSetup)
    ->Arg(100)
    ->Arg(1000)
    ->Arg(10000)
    ->Arg(30000)
    ->Arg(100000)
    ->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_CheckStageTransformThenCompare)
    ->Arg(100)
    ->Arg(1000)
    ->Arg(10000)
    ->Arg(30000)
    ->Arg(100000)
    ->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_CheckStageAreaWeighted)
    ->Arg(100)
    ->Arg(1000)
    ->Arg(10000)
    ->Arg(100000)
    ->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_CheckStageRays)
    ->ArgsProduct({{100, 1000, 10000}, {0, 1, 2, 3}})
    ->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_CheckStageRaysDirect)
    ->ArgsProduct({{100, 1000, 10000}, {0, 2}})
    ->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_RayInferenceSetup)
    ->ArgsProduct({{100, 1000, 10000}, {0, 1, 2, 3}})
    ->Unit(benchmark::kMicrosecond);
// 10^5 cells would take minutes per iteration with the nested loops.
BENCHMARK(BM_CheckStageThesisBaseline)
    ->Arg(100)
    ->Arg(1000)
    ->Arg(10000)
    ->Arg(30000)
    ->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace fleetmap::bench

BENCHMARK_MAIN();

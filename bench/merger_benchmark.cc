// The merger's own cost per update, without DDS (merger/fleet_merger.h):
// N agents mapping one synthetic world, each from its own frame; one
// iteration submits a new revision of one agent and rebuilds the merged map.
//   BM_SubmitOther/cells/agents: a non-anchor agent's update (one pairwise
//     match against the anchor, then the rebuild);
//   BM_SubmitAnchor/cells/agents: the anchor's update (every other agent is
//     matched again: the merged map is a function of the latest maps);
//   BM_FastOther, BM_FastAnchor: the same updates with SubmitMode::kFast
//     (the service's mode while maps keep arriving: the agent's alignment
//     re-verified with its rivals, the sum updated for its share; the
//     counter `tried` says how many candidates that judged);
//   BM_Settle/cells/agents: Settle() after one fast update of every agent
//     (what the service does once maps stop arriving);
//   BM_MatchPair/cells: one MatchMaps of two such maps with the merger's
//     matching options;
//   BM_VerifyMatch/rivals: the fast path's re-check of one match on real
//     SLAM maps of the symmetric room's tours (tracks 4 and 6, seed 1, 1 m;
//     RoomToursTest.TheFastPathAsksForTheLeadAsTheFullMatchDoes): the
//     highest-scoring candidate, as if an earlier revision had merged on it,
//     verified alone (0) or beside its rivals (1), as the merger does since
//     2026-12-18.
//   BM_SubmitOtherRays, BM_FastOtherRays: BM_SubmitOther and BM_FastOther
//     with the matching of config/matching-rays.txtpb (visibility inferred
//     along rays, on the fused evaluator's ray tables since 2026-12-25),
//     against the shipped matching in the same run;
//   BM_FastOtherPrepared, BM_FastOtherRaysPrepared: the fast updates with
//     the map's prior side made outside the timing (PrepareAgentMap), as
//     the service's decoding thread makes it;
//   BM_FastOtherRaysObserved(Prepared): the same with
//     config/matching-rays-observed.txtpb (the not-seen half at 3 m, an
//     observed overlap of 3; since 2026-12-25, last).
// The merger runs with the shipped config/merger.txtpb (since 2026-12-18;
// before, with the built-in defaults), agent00 as the anchor.
#include <algorithm>
#include <vector>

#include <benchmark/benchmark.h>

#include "bench/merger_setup.h"
#include "core/evaluation/thesis_evaluation.h"
#include "core/io/map_file.h"
#include "core/matching/map_matcher.h"
#include "core/scenario/scenario_geometry.h"
#include "merger/fleet_merger.h"

namespace fleetmap {
namespace {

// The merger's maps in the canonical form FromProto makes, as the service's
// maps come from DDS (SubmitInput::kDecoded).
std::vector<HybridMap> Agents(int cells, int agents) {
  std::vector<HybridMap> maps;
  for (const HybridMap& m : bench::WorldViews(cells, agents)) {
    maps.push_back(*FromProto(ToProto(m)));
  }
  return maps;
}

// The shipped config/merger.txtpb with agent00 as the anchor; with
// `matching` (a shipped matching config's name, e.g. "matching-rays"), its
// matching replaced by config/MATCHING.txtpb's.
MergerOptions Options(const char* matching = nullptr) {
  proto::MergerConfig config = bench::ShippedMergerConfig();
  config.set_anchor_agent_id("agent00");
  MergerOptions options = *MergerOptionsFromProto(config, "config/merger.txtpb");
  if (matching != nullptr) options.matching = bench::ShippedMatchingOptions(matching);
  return options;
}

// prepared: the map handed over with its prior side made outside the
// timing (PrepareAgentMap), as the service's decoding thread hands it over.
void Submit(benchmark::State& state, bool anchor, SubmitMode mode, const char* matching = nullptr,
            bool prepared = false) {
  const int cells = static_cast<int>(state.range(0));
  const int agents = static_cast<int>(state.range(1));
  std::vector<HybridMap> maps = Agents(cells, agents);
  const MergerOptions options = Options(matching);
  FleetMerger merger(options);
  merger.Submit(maps);
  if (merger.placement().size() != maps.size()) {
    state.SkipWithError("not every agent merged");
    return;
  }
  std::uint64_t revision = 1;
  HybridMap& m = maps[anchor ? 0 : 1];
  for (auto _ : state) {
    // The service moves each decoded map into Submit; the copy that stands
    // in for decoding is not timed (BM_DecodeAgentMap in fleet_benchmark
    // times decoding).
    state.PauseTiming();
    m.revision = ++revision;
    std::vector<PreparedAgentMap> batch;
    batch.push_back(prepared ? PrepareAgentMap(m, options.matching)
                             : PreparedAgentMap{m, nullptr, nullptr});
    state.ResumeTiming();
    benchmark::DoNotOptimize(merger.Submit(std::move(batch), mode, SubmitInput::kDecoded));
  }
  if (mode == SubmitMode::kFast && !merger.provisional()) {
    state.SkipWithError("the fast path did not apply");
  }
  state.counters["cells"] = static_cast<double>(maps.front().visibility.num_cells());
  // Candidates the updated agent's last match judged: on the fast path the
  // earlier match and its rivals (VerifyMatch), each one check-stage
  // evaluation.
  state.counters["tried"] = merger.reports().at(m.agent_id).candidates_tried;
}

void BM_SubmitOther(benchmark::State& state) { Submit(state, false, SubmitMode::kCanonical); }
void BM_SubmitAnchor(benchmark::State& state) { Submit(state, true, SubmitMode::kCanonical); }
void BM_FastOther(benchmark::State& state) { Submit(state, false, SubmitMode::kFast); }
void BM_FastAnchor(benchmark::State& state) { Submit(state, true, SubmitMode::kFast); }
void BM_SubmitOtherRays(benchmark::State& state) {
  Submit(state, false, SubmitMode::kCanonical, "matching-rays");
}
void BM_FastOtherRays(benchmark::State& state) {
  Submit(state, false, SubmitMode::kFast, "matching-rays");
}
void BM_FastOtherPrepared(benchmark::State& state) {
  Submit(state, false, SubmitMode::kFast, nullptr, true);
}
void BM_FastOtherRaysPrepared(benchmark::State& state) {
  Submit(state, false, SubmitMode::kFast, "matching-rays", true);
}
void BM_FastOtherRaysObserved(benchmark::State& state) {
  Submit(state, false, SubmitMode::kFast, "matching-rays-observed");
}
void BM_FastOtherRaysObservedPrepared(benchmark::State& state) {
  Submit(state, false, SubmitMode::kFast, "matching-rays-observed", true);
}

void BM_Settle(benchmark::State& state) {
  std::vector<HybridMap> maps =
      Agents(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)));
  FleetMerger merger(Options());
  merger.Submit(maps);
  std::uint64_t revision = 1;
  for (auto _ : state) {
    state.PauseTiming();
    ++revision;
    for (HybridMap& m : maps) {
      m.revision = revision;
      merger.Submit({m}, SubmitMode::kFast, SubmitInput::kDecoded);
    }
    state.ResumeTiming();
    benchmark::DoNotOptimize(merger.Settle());
  }
  if (merger.placement().size() != maps.size()) state.SkipWithError("not every agent merged");
}

void BM_MatchPair(benchmark::State& state) {
  const std::vector<HybridMap> maps = Agents(static_cast<int>(state.range(0)), 2);
  const MergerOptions options = Options();
  const Result<MatchResult> once = MatchMaps(maps[0], maps[1], options.matching);
  if (!once || once->verdict != MatchVerdict::kMerged) {
    state.SkipWithError("the two views did not merge");
    return;
  }
  for (auto _ : state) benchmark::DoNotOptimize(MatchMaps(maps[0], maps[1], options.matching));
}

// Two maps of the room's tours and the match VerifyMatch re-checks.
struct ToursMatch {
  HybridMap user, prior;
  MatchResult earlier;  // merged on the highest-scoring candidate
  bool ok = false;
};

const ToursMatch& RoomToursMatch(const MatchingOptions& options) {
  static const ToursMatch match = [&options] {
    ToursMatch m;
    const Scenario scenario = bench::ShippedScenario("room_tours");
    const ScenarioGeometry geometry(scenario);
    const ThesisEvaluationOptions evaluation;
    m.user = BuildTrackMap(geometry, *scenario.FindTrack(4), evaluation).per_hex.at(1);
    m.prior = BuildTrackMap(geometry, *scenario.FindTrack(6), evaluation).per_hex.at(1);
    const Result<MatchResult> full = MatchMaps(m.user, m.prior, options);
    if (!full) return m;
    const auto top = std::ranges::find(full->tried, CheckOutcome::kRejectedNotSeparated,
                                       &CandidateCheck::outcome);
    if (top == full->tried.end()) return m;
    m.earlier = *full;
    m.earlier.verdict = MatchVerdict::kMerged;
    m.earlier.accepted_candidate = top->candidate_index;
    m.earlier.associations = full->candidates[top->candidate_index].associations;
    m.earlier.user_from_prior = full->candidates[top->candidate_index].user_from_prior;
    m.ok = true;
    return m;
  }();
  return match;
}

void BM_VerifyMatch(benchmark::State& state) {
  const MatchingOptions options = Options().matching;
  const ToursMatch& m = RoomToursMatch(options);
  if (!m.ok) {
    state.SkipWithError("the full match did not refuse a top candidate for want of a lead");
    return;
  }
  std::vector<std::vector<Association>> rivals;
  if (state.range(0) != 0) {
    rivals = RivalAssociations(m.earlier, m.prior.transmitters, options.separation_distance_m);
  }
  for (auto _ : state) {
    benchmark::DoNotOptimize(
        VerifyMatch(m.user, m.prior, m.earlier.associations, options, {}, rivals));
  }
  state.counters["rivals"] = static_cast<double>(rivals.size());
  state.counters["cells"] = static_cast<double>(m.prior.visibility.num_cells());
}

BENCHMARK(BM_VerifyMatch)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_MatchPair)->Arg(1000)->Arg(10000)->Arg(100000)->Unit(benchmark::kMillisecond);
// (cells, agents) of the updates of a non-anchor agent.
void OtherAgentSizes(benchmark::internal::Benchmark* b) {
  b->Args({1000, 20})->Args({10000, 5})->Args({10000, 20})->Args({10000, 50})->Args({100000, 5});
  b->Unit(benchmark::kMillisecond);
}
BENCHMARK(BM_SubmitOther)->Apply(OtherAgentSizes);
BENCHMARK(BM_SubmitAnchor)->Args({10000, 20})->Unit(benchmark::kMillisecond);
BENCHMARK(BM_FastOther)->Apply(OtherAgentSizes);
BENCHMARK(BM_FastAnchor)->Args({10000, 20})->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Settle)->Args({10000, 20})->Iterations(3)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_SubmitOtherRays)->Args({1000, 20})->Args({10000, 20})->Unit(benchmark::kMillisecond);
BENCHMARK(BM_FastOtherRays)->Args({1000, 20})->Args({10000, 20})->Unit(benchmark::kMillisecond);
BENCHMARK(BM_FastOtherPrepared)->Args({1000, 20})->Args({10000, 20})->Unit(benchmark::kMillisecond);
BENCHMARK(BM_FastOtherRaysPrepared)
    ->Args({1000, 20})
    ->Args({10000, 20})
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_FastOtherRaysObserved)
    ->Args({1000, 20})
    ->Args({10000, 20})
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_FastOtherRaysObservedPrepared)
    ->Args({1000, 20})
    ->Args({10000, 20})
    ->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace fleetmap

// main(): bench/service_benchmark_main.cc.

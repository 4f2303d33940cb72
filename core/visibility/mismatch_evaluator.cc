#include "core/visibility/mismatch_evaluator.h"

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <cstring>

#include "core/common/result.h"
#include "core/hexgrid/cell_mover.h"

#if defined(__SSE2__)
#include <emmintrin.h>
#endif
#if defined(__x86_64__) && defined(__GNUC__)
#include <immintrin.h>
#define FLEETMAP_HAVE_AVX2_PATH 1
#endif

// The hot loops below are compiled for x86-64-v4 (AVX-512), AVX2, SSSE3
// (byte shuffles) and the baseline and dispatched at load time (GCC function
// multiversioning on x86-64 Linux). The arithmetic is the same in every
// version (the build disables FMA contraction, CMakeLists.txt), so the
// results are too.
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__) && defined(__linux__)
#define FLEETMAP_MULTIVERSION \
  __attribute__((target_clones("arch=x86-64-v4", "avx2", "ssse3", "default")))
#else
#define FLEETMAP_MULTIVERSION
#endif
#define FLEETMAP_INLINE __attribute__((always_inline)) inline

namespace fleetmap {
namespace {

constexpr int kLanes = VisibilityMismatchEvaluator::kLanes;
using GatherPlan = VisibilityMismatchEvaluator::GatherPlan;
using GatherStep = VisibilityMismatchEvaluator::GatherStep;
using Slot = VisibilityMismatchEvaluator::Slot;

// Eight fixed-point ratios, one per lane, a lane mask and sixteen byte
// indices (GCC/Clang vector extensions: SSE2 or better on x86-64, NEON on
// AArch64, plain code elsewhere).
using RatioLanes = std::uint16_t __attribute__((vector_size(16)));
using LaneMask = std::int16_t __attribute__((vector_size(16)));
using ByteLanes = std::uint8_t __attribute__((vector_size(16)));

template <typename To, typename From>
FLEETMAP_INLINE To As(const From& from) {
  static_assert(sizeof(To) == sizeof(From));
  To to;
  std::memcpy(&to, &from, sizeof to);
  return to;
}

// Whether any lane of the mask is set (one movemask on x86-64).
FLEETMAP_INLINE bool AnyLane(LaneMask mask) {
#if defined(__SSE2__)
  return _mm_movemask_epi8(As<__m128i>(mask)) != 0;
#else
  const auto words = As<std::array<std::uint64_t, 2>>(mask);
  return (words[0] | words[1]) != 0;
#endif
}

// Calls f(cell index, column, counters) for every counter of the map, with
// columns[id] looked up through a cache of the previous cell's ids by
// position: cells usually hold the same sorted ids as the cell before.
// With assign, ids not in columns get the next column first.
template <typename F>
void ForEachColumn(const VisibilityMap& map, absl::flat_hash_map<TransmitterId, int>& columns,
                   bool assign, F f) {
  std::vector<std::pair<TransmitterId, int>> cache;
  for (std::size_t i = 0; i < map.num_cells(); ++i) {
    const VisibilityMap::Counters& counters = map.cells()[i].counters;
    if (cache.size() < counters.size()) cache.resize(counters.size(), {0, -1});
    for (std::size_t k = 0; k < counters.size(); ++k) {
      const TxCounters& t = counters[k];
      if (cache[k].second < 0 || cache[k].first != t.id) {
        const auto it = assign ? columns.try_emplace(t.id, static_cast<int>(columns.size())).first
                               : columns.find(t.id);
        cache[k] = {t.id, it->second};
      }
      f(i, cache[k].second, t);
    }
  }
}

// A dense column for every transmitter id present in the map.
absl::flat_hash_map<TransmitterId, int> ColumnsOf(const VisibilityMap& map) {
  absl::flat_hash_map<TransmitterId, int> columns;
  ForEachColumn(map, columns, true, [](std::size_t, int, const TxCounters&) {});
  return columns;
}

std::size_t RoundUpToLanes(std::size_t n) { return (n + kLanes - 1) / kLanes * kLanes; }

// The gather plan for lanes k < columns.size() reading row column
// columns[k]: for each group of kLanes lanes, one step per chunk of 8
// columns the group reads, in order of first use.
void PlanGather(const std::vector<int>& columns, GatherPlan& plan) {
  plan.steps.clear();
  plan.group_begin.clear();
  for (std::size_t group = 0; group < columns.size(); group += kLanes) {
    plan.group_begin.push_back(static_cast<int>(plan.steps.size()));
    const std::size_t end = std::min(columns.size(), group + kLanes);
    for (std::size_t k = group; k < end; ++k) {
      const int offset = columns[k] / kLanes * kLanes;
      auto step = std::find_if(plan.steps.begin() + plan.group_begin.back(), plan.steps.end(),
                               [&](const GatherStep& s) { return s.offset == offset; });
      if (step == plan.steps.end()) {
        plan.steps.push_back(GatherStep{.offset = offset});
        step = plan.steps.end() - 1;
      }
      const int lane = static_cast<int>(k - group);
      const int column = columns[k] - offset;
      step->shuffle[2 * lane] = static_cast<std::uint8_t>(2 * column);
      step->shuffle[2 * lane + 1] = static_cast<std::uint8_t>(2 * column + 1);
      step->select[lane] = -1;
    }
  }
  plan.group_begin.push_back(static_cast<int>(plan.steps.size()));
}

// A gather step in registers.
struct LaneStep {
  explicit LaneStep(const GatherStep& step)
      : offset(step.offset),
        shuffle(As<ByteLanes>(step.shuffle)),
        select(As<LaneMask>(step.select)) {}
  std::int32_t offset;
  ByteLanes shuffle;
  LaneMask select;
};

// The step's columns of the table row in the lanes it selects, anything in
// the others: one byte shuffle (pshufb with SSSE3, TBL on NEON).
FLEETMAP_INLINE RatioLanes Shuffled(const FixedRatio* row, const LaneStep& step) {
  ByteLanes bytes;
  std::memcpy(&bytes, row + step.offset, sizeof bytes);  // 8 ratios; rows are whole chunks
#if defined(__clang__)
  ByteLanes shuffled;
  for (int b = 0; b < 16; ++b) shuffled[b] = bytes[step.shuffle[b] & 15];
  return As<RatioLanes>(shuffled);
#else
  return As<RatioLanes>(__builtin_shuffle(bytes, step.shuffle));
#endif
}

// lanes with the lanes the step selects replaced by the step's columns.
FLEETMAP_INLINE RatioLanes Apply(const FixedRatio* row, const LaneStep& step, RatioLanes lanes) {
  return As<RatioLanes>((As<LaneMask>(Shuffled(row, step)) & step.select) |
                        (As<LaneMask>(lanes) & ~step.select));
}

// Lanes of group g of a table row, per its plan; lanes no step fills hold
// kNoEvidence (and so take no part).
FLEETMAP_INLINE RatioLanes Gather(const FixedRatio* row, const GatherPlan& plan, int g) {
  RatioLanes lanes = RatioLanes{} + kNoEvidence;
  for (int s = plan.group_begin[g]; s < plan.group_begin[g + 1]; ++s) {
    lanes = Apply(row, LaneStep(plan.steps[s]), lanes);
  }
  return lanes;
}

// The rule of HexagonComparison::AddPair (eq. 3.14), eight pairs at a time.
struct LaneRule {
  explicit LaneRule(const FixedThreshold& threshold)
      : none(RatioLanes{} + kNoEvidence),
        one(RatioLanes{} + kFixedRatioOne),
        marked_from(RatioLanes{} + static_cast<std::uint16_t>(threshold.marked_from)),
        informative_below(RatioLanes{} + static_cast<std::uint16_t>(threshold.informative_below)) {}
  RatioLanes none, one, marked_from, informative_below;
};

// The flipped-lane mask of pair group g (Scratch::flipped).
FLEETMAP_INLINE LaneMask FlippedLanes(const std::int16_t* flipped, int g) {
  LaneMask mask;
  std::memcpy(&mask, flipped + g * kLanes, sizeof mask);
  return mask;
}

struct LaneComparison {
  LaneMask takes_part{}, marked{}, informative{};
  // With rays (CompareRows): the lanes where both sides showed their
  // observed ratio, for VisibilityMismatch::n_observed; else unset.
  LaneMask observed{};

  // Pairs of the lanes in valid (all by default); lanes set in flipped are
  // judged informative on Flipped ratios (HexagonComparison::AddJudgedPair).
  FLEETMAP_INLINE void Add(RatioLanes u, RatioLanes p, const LaneRule& rule, LaneMask flipped,
                           LaneMask valid = LaneMask{} - 1) {
    const LaneMask takes = (u != rule.none) & (p != rule.none) & valid;
    const RatioLanes smaller = u < p ? u : p;  // pminuw/pmaxuw from SSE4.1 on
    const RatioLanes larger = u < p ? p : u;
    const RatioLanes lower = As<RatioLanes>((As<LaneMask>(smaller) & ~flipped) |
                                            (As<LaneMask>(rule.one - larger) & flipped));
    takes_part |= takes;
    marked |= takes & (larger - smaller >= rule.marked_from);
    informative |= takes & (lower < rule.informative_below);
  }
};

struct Tally {
  int n_common = 0, n_marked = 0, n_informative = 0;
  int n_observed = 0;  // with rays only (LaneComparison::observed); else left 0

  // Counts the hexagon if counted is set (marked and informative lanes
  // take part, so either implies compared).
  FLEETMAP_INLINE void Count(const LaneComparison& c, bool counted) {
#if defined(__SSE2__)
    // One movemask for two masks: bits 0-7 take part, 8-15 marked.
    const auto bits = static_cast<unsigned>(
        _mm_movemask_epi8(_mm_packs_epi16(As<__m128i>(c.takes_part), As<__m128i>(c.marked))));
    n_common += counted & ((bits & 0xffu) != 0);
    n_marked += counted & (bits > 0xffu);
#else
    n_common += counted & AnyLane(c.takes_part);
    n_marked += counted & AnyLane(c.marked);
#endif
    n_informative += counted & AnyLane(c.informative);
    n_observed += counted & AnyLane(c.observed);
  }
};

// Pass 1 over a dense user index: the slot of the dense index each moved
// prior centre lands in (width_q * width_r, the sentinel's slot, where it
// lands outside the box), landed as CellMover lands it. Written so that GCC
// vectorizes it (4 centres per AVX2 operation; the file is compiled with
// -fno-trapping-math, which lets it if-convert without changing a result).
// The index itself is read in the scalar counting loop that follows: GCC
// emulates a gather here, which costs more than the scalar loads there.
struct DenseLanding {
  const double* x;
  const double* y;
  std::size_t n;
  std::int32_t q0, r0;
  std::uint32_t width_q, width_r;
};

FLEETMAP_MULTIVERSION void LandDense(const DenseLanding& in, const CellMover& mover_ref,
                                     std::int32_t* __restrict slots) {
  const CellMover mover = mover_ref;  // local copies: no aliasing with slots
  const DenseLanding d = in;
  for (std::size_t i = 0; i < d.n; ++i) {
    const HexCell cell = mover.Land(d.x[i], d.y[i]);
    // Unsigned differences: out-of-box cells on either side compare large.
    const std::uint32_t dq = static_cast<std::uint32_t>(cell.q) - static_cast<std::uint32_t>(d.q0);
    const std::uint32_t dr = static_cast<std::uint32_t>(cell.r) - static_cast<std::uint32_t>(d.r0);
    const bool inside = (dq < d.width_q) & (dr < d.width_r);
    slots[i] = static_cast<std::int32_t>(inside ? dq * d.width_r + dr : d.width_q * d.width_r);
  }
}

// Pass 2: eq. 3.14 for every user hexagon with a single prior hexagon,
// without unpredictable branches: every prior hexagon is compared against
// the user hexagon it lands in (user row -1, all kNoEvidence, where it lands
// nowhere: nothing takes part), and the result counts where it lands alone;
// the ones that share their landing hexagon are listed in shared (in source
// order) instead.
struct Landings {
  const std::int32_t* rows;  // user row per prior hexagon, -1: none
  std::size_t n;
  const std::uint8_t* landed;  // prior hexagons per user row, at row + 1; 0 at row -1
  const FixedRatio* user_h;    // rows -1 (all kNoEvidence), 0, 1, ...
  std::size_t user_stride;
  const FixedRatio* prior_h;
  std::size_t prior_stride;
  const GatherPlan* user_plan;
  const GatherPlan* prior_plan;
  const FixedThreshold* threshold;
  const std::int16_t* flipped;  // per pair lane: -1 where judged on Flipped ratios
  // With rays: the plans of the pairs' inferred columns; else nullptr.
  const GatherPlan* user_inferred_plan = nullptr;
  const GatherPlan* prior_inferred_plan = nullptr;

  bool one_step() const {
    return user_inferred_plan == nullptr && user_plan->steps.size() == 1 &&
           prior_plan->steps.size() == 1;
  }
};

// Lanes of a where mask is set, of b elsewhere.
FLEETMAP_INLINE RatioLanes Select(LaneMask mask, RatioLanes a, RatioLanes b) {
  return As<RatioLanes>((As<LaneMask>(a) & mask) | (As<LaneMask>(b) & ~mask));
}

// Eq. 3.14 for one user row against one prior row, every group of pairs.
// With rays, a side without an observed ratio for a pair shows its inferred
// one where the other side observed (WithInferredWhereOtherObserved); where
// neither observed, the user's lane stays kNoEvidence, so an inferred ratio
// is never compared with an inferred one.
FLEETMAP_INLINE LaneComparison CompareRows(const Landings& d, const LaneRule& rule, int num_groups,
                                           const FixedRatio* user_row,
                                           const FixedRatio* prior_row) {
  LaneComparison comparison;
  for (int g = 0; g < num_groups; ++g) {
    RatioLanes u = Gather(user_row, *d.user_plan, g);
    RatioLanes p = Gather(prior_row, *d.prior_plan, g);
    if (d.user_inferred_plan != nullptr) {
      const LaneMask user_observed = u != rule.none;
      const LaneMask prior_observed = p != rule.none;
      comparison.observed |= user_observed & prior_observed;  // both kNoEvidence elsewhere
      u = Select(user_observed, u,
                 Select(prior_observed, Gather(user_row, *d.user_inferred_plan, g), rule.none));
      p = Select(prior_observed, p, Gather(prior_row, *d.prior_inferred_plan, g));
    }
    comparison.Add(u, p, rule, FlippedLanes(d.flipped, g));
  }
  return comparison;
}

// kOneStep: both plans are one step (a single group of <= 8 pairs reading
// one 8-column chunk per side, the usual case), held in registers.
// Prior hexagons [begin, d.n); the tally and shared list continue those
// of [0, begin).
template <bool kOneStep>
FLEETMAP_INLINE Tally CompareLoop(const Landings& d, std::size_t begin, Tally tally,
                                  std::uint32_t* __restrict shared, std::size_t& num_shared) {
  const LaneRule rule(*d.threshold);
  const int num_groups = static_cast<int>(d.user_plan->group_begin.size()) - 1;
  const LaneStep user_step(d.user_plan->steps.front());
  const LaneStep prior_step(d.prior_plan->steps.front());
  const LaneMask flipped0 = FlippedLanes(d.flipped, 0);
  std::size_t n_shared = num_shared;
  for (std::size_t i = begin; i < d.n; ++i) {
    const std::int32_t row = d.rows[i];
    const bool shares = d.landed[row + 1] > 1;
    shared[n_shared] = static_cast<std::uint32_t>(i);
    n_shared += shares;
    const FixedRatio* user_row = d.user_h + std::ptrdiff_t{row} * std::ptrdiff_t(d.user_stride);
    const FixedRatio* prior_row = d.prior_h + i * d.prior_stride;
    LaneComparison comparison;
    if constexpr (kOneStep) {  // both steps select the lanes of the pairs
      comparison.Add(Shuffled(user_row, user_step), Shuffled(prior_row, prior_step), rule, flipped0,
                     user_step.select);
    } else {
      comparison = CompareRows(d, rule, num_groups, user_row, prior_row);
    }
    tally.Count(comparison, !shares);
  }
  num_shared = n_shared;
  return tally;
}

FLEETMAP_MULTIVERSION Tally CompareLandingsFrom(const Landings& d, std::size_t begin, Tally tally,
                                                std::uint32_t* shared, std::size_t& num_shared) {
  return d.one_step() ? CompareLoop<true>(d, begin, tally, shared, num_shared)
                      : CompareLoop<false>(d, begin, tally, shared, num_shared);
}

#if defined(FLEETMAP_HAVE_AVX2_PATH)
#define FLEETMAP_AVX2 __attribute__((target("avx2")))

// The 16 bytes at bytes in both halves.
FLEETMAP_AVX2 FLEETMAP_INLINE __m256i Twice(const void* bytes) {
  return _mm256_broadcastsi128_si256(_mm_loadu_si128(static_cast<const __m128i*>(bytes)));
}

// 8 ratios from a in the low half, 8 from b in the high one.
FLEETMAP_AVX2 FLEETMAP_INLINE __m256i LoadTwo(const FixedRatio* a, const FixedRatio* b) {
  return _mm256_inserti128_si256(
      _mm256_castsi128_si256(_mm_loadu_si128(reinterpret_cast<const __m128i*>(a))),
      _mm_loadu_si128(reinterpret_cast<const __m128i*>(b)), 1);
}

// CompareLoop<true> for two prior hexagons per 256-bit vector (one per
// 128-bit half: vpshufb shuffles within halves, so the one-step shuffles
// serve both), on pairs [0, d.n & ~1). The same integer rule as
// LaneComparison::Add and Tally::Count, so the same result.
FLEETMAP_AVX2 Tally CompareOneStepPairsAvx2(const Landings& d, std::uint32_t* __restrict shared,
                                            std::size_t& num_shared) {
  const GatherStep& user_step = d.user_plan->steps.front();
  const GatherStep& prior_step = d.prior_plan->steps.front();
  const __m256i user_shuffle = Twice(user_step.shuffle);
  const __m256i prior_shuffle = Twice(prior_step.shuffle);
  const __m256i select = Twice(user_step.select);
  const __m256i none = _mm256_set1_epi16(static_cast<std::int16_t>(kNoEvidence));
  const __m256i marked_from =
      _mm256_set1_epi16(static_cast<std::int16_t>(d.threshold->marked_from));
  const __m256i informative_below =
      _mm256_set1_epi16(static_cast<std::int16_t>(d.threshold->informative_below));
  const __m256i one = _mm256_set1_epi16(static_cast<std::int16_t>(kFixedRatioOne));
  const __m256i flipped = Twice(d.flipped);
  const FixedRatio* const user_h = d.user_h + user_step.offset;
  const auto user_stride = static_cast<std::ptrdiff_t>(d.user_stride);
  Tally tally;
  std::size_t n_shared = 0;
  const std::size_t n = d.n & ~std::size_t{1};
  for (std::size_t i = 0; i < n; i += 2) {
    const std::int32_t row0 = d.rows[i];
    const std::int32_t row1 = d.rows[i + 1];
    const bool shares0 = d.landed[row0 + 1] > 1, shares1 = d.landed[row1 + 1] > 1;
    shared[n_shared] = static_cast<std::uint32_t>(i);
    n_shared += shares0;
    shared[n_shared] = static_cast<std::uint32_t>(i + 1);
    n_shared += shares1;
    const FixedRatio* user0 = user_h + std::ptrdiff_t{row0} * user_stride;
    const FixedRatio* user1 = user_h + std::ptrdiff_t{row1} * user_stride;
    const FixedRatio* prior0 = d.prior_h + i * d.prior_stride + prior_step.offset;
    const __m256i u = _mm256_shuffle_epi8(LoadTwo(user0, user1), user_shuffle);
    const __m256i p = _mm256_shuffle_epi8(LoadTwo(prior0, prior0 + d.prior_stride), prior_shuffle);
    // takes = (u != none) & (p != none) & select
    const __m256i takes = _mm256_andnot_si256(
        _mm256_or_si256(_mm256_cmpeq_epi16(u, none), _mm256_cmpeq_epi16(p, none)), select);
    const __m256i smaller = _mm256_min_epu16(u, p);
    const __m256i larger = _mm256_max_epu16(u, p);
    const __m256i difference = _mm256_sub_epi16(larger, smaller);
    // lower = flipped ? one - larger : smaller (LaneComparison::Add).
    const __m256i lower = _mm256_or_si256(_mm256_andnot_si256(flipped, smaller),
                                          _mm256_and_si256(flipped, _mm256_sub_epi16(one, larger)));
    // Unsigned a >= b as max(a, b) == a; a < b as its complement.
    const __m256i marked = _mm256_and_si256(
        takes, _mm256_cmpeq_epi16(_mm256_max_epu16(difference, marked_from), difference));
    const __m256i informative = _mm256_andnot_si256(
        _mm256_cmpeq_epi16(_mm256_max_epu16(lower, informative_below), lower), takes);
    // Per 128-bit half: bytes 0-7 take part, 8-15 marked (as Tally::Count).
    const auto bits =
        static_cast<std::uint32_t>(_mm256_movemask_epi8(_mm256_packs_epi16(takes, marked)));
    const auto informative_bits = static_cast<std::uint32_t>(_mm256_movemask_epi8(informative));
    const bool counted0 = !shares0, counted1 = !shares1;
    tally.n_common += (counted0 & ((bits & 0xffu) != 0)) + (counted1 & ((bits & 0xff0000u) != 0));
    tally.n_marked +=
        (counted0 & ((bits & 0xff00u) != 0)) + (counted1 & ((bits & 0xff000000u) != 0));
    tally.n_informative += (counted0 & ((informative_bits & 0xffffu) != 0)) +
                           (counted1 & ((informative_bits & 0xffff0000u) != 0));
  }
  num_shared = n_shared;
  return tally;
}

std::atomic<bool> allow_avx2{true};  // VisibilityMismatchEvaluator::AllowAvx2
#endif

// shared needs room for n + 1 entries.
Tally CompareLandings(const Landings& d, std::uint32_t* shared, std::size_t& num_shared) {
  num_shared = 0;
#if defined(FLEETMAP_HAVE_AVX2_PATH)
  static const bool has_avx2 = __builtin_cpu_supports("avx2");
  if (has_avx2 && d.one_step() && allow_avx2.load(std::memory_order_relaxed)) {
    const Tally pairs = CompareOneStepPairsAvx2(d, shared, num_shared);
    return CompareLandingsFrom(d, d.n & ~std::size_t{1}, pairs, shared, num_shared);
  }
#endif
  return CompareLandingsFrom(d, 0, Tally{}, shared, num_shared);
}

// Adds the counter rows of the prior hexagons sources[s] to the
// accumulated rows at element offsets targets[s], in order (the summation
// order of TransformVisibilityMap), a whole row per vector loop.
struct AccumulatedRows {
  const double* seen;
  const double* not_seen;
  std::size_t stride;
  const std::uint32_t* sources;
  const std::uint32_t* targets;
  std::size_t n;
};

FLEETMAP_MULTIVERSION void AccumulateRows(const AccumulatedRows& in, double* __restrict seen,
                                          double* __restrict not_seen) {
  const AccumulatedRows d = in;  // a local copy: no aliasing with the outputs
  if (d.stride % kLanes != 0) __builtin_unreachable();  // rows are whole chunks: no remainder loop
  for (std::size_t s = 0; s < d.n; ++s) {
    if (s + 16 < d.n) {
      __builtin_prefetch(d.seen + d.sources[s + 16] * d.stride);
      __builtin_prefetch(d.not_seen + d.sources[s + 16] * d.stride);
    }
    const double* __restrict add_seen = d.seen + d.sources[s] * d.stride;
    const double* __restrict add_not_seen = d.not_seen + d.sources[s] * d.stride;
    double* __restrict to_seen = seen + d.targets[s];
    double* __restrict to_not_seen = not_seen + d.targets[s];
    for (std::size_t c = 0; c < d.stride; ++c) {
      to_seen[c] += add_seen[c];
      to_not_seen[c] += add_not_seen[c];
    }
  }
}

// FixedHexRatio of count accumulated (W_Y, W_N) pairs, vectorized.
FLEETMAP_MULTIVERSION void FixedHexRatios(const double* __restrict seen,
                                          const double* __restrict not_seen, std::size_t count,
                                          FixedRatio* __restrict out) {
  for (std::size_t k = 0; k < count; ++k) out[k] = FixedHexRatio(seen[k], not_seen[k]);
}

// Eq. 3.14 for the user hexagons where several prior hexagons landed, on
// the fixed-point ratios of their accumulated counters (rows like the prior
// table's, in the order of user_rows).
FLEETMAP_MULTIVERSION Tally CompareAccumulated(const Landings& d,
                                               const std::vector<std::uint32_t>& user_rows,
                                               const FixedRatio* prior_h) {
  const LaneRule rule(*d.threshold);
  const int num_groups = static_cast<int>(d.user_plan->group_begin.size()) - 1;
  Tally tally;
  for (std::size_t b = 0; b < user_rows.size(); ++b) {
    const FixedRatio* user_row = d.user_h + user_rows[b] * d.user_stride;
    const FixedRatio* prior_row = prior_h + b * d.prior_stride;
    tally.Count(CompareRows(d, rule, num_groups, user_row, prior_row), true);
  }
  return tally;
}

}  // namespace

void VisibilityMismatchEvaluator::AllowAvx2([[maybe_unused]] bool allowed) {
#if defined(FLEETMAP_HAVE_AVX2_PATH)
  allow_avx2.store(allowed, std::memory_order_relaxed);
#endif
}

namespace {

// A table of either side with its Table part filled for map, with room
// for spare columns after the map's (without evidence in every row).
template <typename T>
std::shared_ptr<T> NewTable(const VisibilityMap& map, std::size_t spare) {
  auto table = std::make_shared<T>();
  table->num_cells = map.num_cells();
  table->hex_side_m = map.hex_side_m();
  table->column = ColumnsOf(map);
  table->stride = RoundUpToLanes(table->column.size() + spare);
  return table;
}

// The table's base rate per column (SeenShare) from its fixed-point H ratios
// (rows of stride, num_cells of them from rows): kNoEvidence is exactly "no
// evidence" and the ratios are FixedHexRatio's, so the counts are
// CountsAsSeen's. One pass over the ratios, a small part of compiling.
void FillSeenShares(const FixedRatio* rows, std::size_t num_cells,
                    VisibilityMismatchEvaluator::Table& table) {
  const std::size_t columns = table.column.size();
  std::vector<std::uint32_t> with_evidence(columns, 0), seen(columns, 0);
  for (std::size_t i = 0; i < num_cells; ++i) {
    const FixedRatio* row = rows + i * table.stride;
    for (std::size_t k = 0; k < columns; ++k) {
      with_evidence[k] += row[k] != kNoEvidence;
      seen[k] += SeenRatio(row[k]);
    }
  }
  table.seen_share.resize(columns);
  for (std::size_t k = 0; k < columns; ++k)
    table.seen_share[k] = BaseRate(seen[k], with_evidence[k]);
}

using UserTable = VisibilityMismatchEvaluator::UserTable;
using PriorTable = VisibilityMismatchEvaluator::PriorTable;

std::shared_ptr<const UserTable> CompileUserTable(const VisibilityMap& user, std::size_t spare) {
  auto table = NewTable<UserTable>(user, spare);
  UserTable& t = *table;
  t.h.assign((user.num_cells() + 1) * t.stride, kNoEvidence);  // + row -1
  std::int64_t q_min = 0, q_max = -1, r_min = 0, r_max = -1;
  for (std::size_t i = 0; i < user.num_cells(); ++i) {
    const HexCell c = user.cells()[i].cell;
    if (i == 0) {
      q_min = q_max = c.q;
      r_min = r_max = c.r;
    }
    q_min = std::min<std::int64_t>(q_min, c.q);
    q_max = std::max<std::int64_t>(q_max, c.q);
    r_min = std::min<std::int64_t>(r_min, c.r);
    r_max = std::max<std::int64_t>(r_max, c.r);
  }
  {  // the user's H ratios, vectorized through (W_Y, W_N) tables
    const std::size_t size = user.num_cells() * t.stride;
    std::vector<double> seen(size, 0.0), not_seen(size, 0.0);
    ForEachColumn(user, t.column, false, [&](std::size_t i, int column, const TxCounters& c) {
      seen[i * t.stride + column] = c.seen;
      not_seen[i * t.stride + column] = c.not_seen;
    });
    FixedHexRatios(seen.data(), not_seen.data(), seen.size(), t.h.data() + t.stride);
  }
  FillSeenShares(t.h.data() + t.stride, user.num_cells(), t);
  // A dense index when the bounding box is not much larger than the map.
  const std::int64_t area = (q_max - q_min + 1) * (r_max - r_min + 1);
  if (!user.empty() && area <= 4 * static_cast<std::int64_t>(user.num_cells()) + 4096) {
    t.dense = true;
    t.q0 = static_cast<std::int32_t>(q_min);
    t.r0 = static_cast<std::int32_t>(r_min);
    t.width_q = static_cast<std::int32_t>(q_max - q_min + 1);
    t.width_r = static_cast<std::int32_t>(r_max - r_min + 1);
    t.dense_index.assign(static_cast<std::size_t>(area) + 1, -1);  // + the sentinel
    for (std::size_t i = 0; i < user.num_cells(); ++i) {
      const HexCell c = user.cells()[i].cell;
      t.dense_index[static_cast<std::size_t>(c.q - t.q0) * t.width_r + (c.r - t.r0)] =
          static_cast<std::int32_t>(i);
    }
  }
  return table;
}

std::shared_ptr<const PriorTable> CompilePriorTable(const VisibilityMap& prior, std::size_t spare) {
  auto table = NewTable<PriorTable>(prior, spare);
  PriorTable& t = *table;
  t.x.reserve(prior.num_cells());
  t.y.reserve(prior.num_cells());
  t.seen.assign(prior.num_cells() * t.stride, 0.0);
  t.not_seen.assign(prior.num_cells() * t.stride, 0.0);
  t.h.resize(prior.num_cells() * t.stride);
  for (const VisibilityMap::Cell& cell : prior.cells()) {
    // The same centres TransformVisibilityMap moves.
    const Eigen::Vector2d centre = prior.grid().CellCenter(cell.cell);
    t.x.push_back(centre.x());
    t.y.push_back(centre.y());
  }
  ForEachColumn(prior, t.column, false, [&](std::size_t i, int column, const TxCounters& c) {
    t.seen[i * t.stride + column] = c.seen;
    t.not_seen[i * t.stride + column] = c.not_seen;
  });
  FixedHexRatios(t.seen.data(), t.not_seen.data(), t.seen.size(), t.h.data());
  FillSeenShares(t.h.data(), prior.num_cells(), t);
  return table;
}

// map's counters under id 2k and inferred's under 2k + 1, k = ids[id]
// (assigned in order of first appearance, map's ids first), in map's cells
// in its order, then inferred's other cells (RaySide).
VisibilityMap WithInferredColumns(const VisibilityMap& map, const VisibilityMap& inferred,
                                  absl::flat_hash_map<TransmitterId, TransmitterId>& ids) {
  VisibilityMap out(map.hex_side_m());
  const auto index = [&ids](TransmitterId id) {
    const auto k = static_cast<TransmitterId>(ids.size());
    FLEETMAP_CHECK(k < (TransmitterId{1} << 31), "too many transmitters for inferred columns");
    return ids.try_emplace(id, k).first->second;
  };
  for (const VisibilityMap* part : {&map, &inferred}) {
    const TransmitterId inferred_bit = part == &inferred ? 1 : 0;
    for (const VisibilityMap::Cell& cell : part->cells()) {
      for (const TxCounters& c : cell.counters) {
        out.Add(cell.cell, 2 * index(c.id) + inferred_bit, c.seen, c.not_seen);
      }
    }
  }
  return out;
}

// The column of transmitter id's observed (or inferred) counters in a table
// of a map made by WithInferredColumns, -1 if it has none.
int InferredMapColumn(const VisibilityMismatchEvaluator::Table& table,
                      const absl::flat_hash_map<TransmitterId, TransmitterId>& ids,
                      TransmitterId id, bool inferred) {
  const auto k = ids.find(id);
  if (k == ids.end()) return -1;
  const auto column = table.column.find(2 * k->second + (inferred ? 1 : 0));
  return column == table.column.end() ? -1 : column->second;
}

}  // namespace

std::shared_ptr<const UserTable> VisibilityMismatchEvaluator::CompileUser(
    const VisibilityMap& user) {
  return CompileUserTable(user, 0);
}

std::shared_ptr<const PriorTable> VisibilityMismatchEvaluator::CompilePrior(
    const VisibilityMap& prior) {
  return CompilePriorTable(prior, 0);
}

VisibilityMismatchEvaluator::VisibilityMismatchEvaluator(const VisibilityMap& user,
                                                         const VisibilityMap& prior,
                                                         double h_threshold)
    : VisibilityMismatchEvaluator(CompileUser(user), user, prior, h_threshold) {}

VisibilityMismatchEvaluator::VisibilityMismatchEvaluator(
    std::shared_ptr<const UserTable> user_table, const VisibilityMap& user,
    const VisibilityMap& prior, double h_threshold, std::shared_ptr<const PriorTable> prior_table)
    : user_(&user),
      threshold_(h_threshold),
      table_(std::move(user_table)),
      prior_(prior_table != nullptr ? std::move(prior_table) : CompilePrior(prior)) {
  FLEETMAP_CHECK(user.hex_side_m() == prior.hex_side_m(), "maps of different hex sizes");
  FLEETMAP_CHECK(table_ != nullptr && table_->num_cells == user.num_cells() &&
                     table_->hex_side_m == user.hex_side_m(),
                 "the user table is not the user map's");
  FLEETMAP_CHECK(prior_->num_cells == prior.num_cells() && prior_->hex_side_m == prior.hex_side_m(),
                 "the prior table is not the prior map's");
  AllocateScratch(prior.num_cells());
}

namespace {

// A side's size and hex size of its map (RaySide).
void DescribeSide(const VisibilityMap& map, const VisibilityMap& inferred,
                  VisibilityMismatchEvaluator::RaySide& side) {
  FLEETMAP_CHECK(inferred.hex_side_m() == map.hex_side_m(),
                 "inferred counters of another hex size than their map's");
  side.of_cells = map.num_cells();
  side.of_hex_side_m = map.hex_side_m();
}

}  // namespace

std::shared_ptr<const VisibilityMismatchEvaluator::RayUserSide>
VisibilityMismatchEvaluator::CompileRayUser(const VisibilityMap& user,
                                            const VisibilityMap& user_inferred) {
  auto side = std::make_shared<RayUserSide>();
  DescribeSide(user, user_inferred, *side);
  side->map = WithInferredColumns(user, user_inferred, side->ids);
  side->table = CompileUserTable(side->map, 1);  // 1 spare: the column without evidence
  return side;
}

std::shared_ptr<const VisibilityMismatchEvaluator::RayPriorSide>
VisibilityMismatchEvaluator::CompileRayPrior(const VisibilityMap& prior,
                                             const VisibilityMap& prior_inferred) {
  auto side = std::make_shared<RayPriorSide>();
  DescribeSide(prior, prior_inferred, *side);
  side->table = CompilePriorTable(WithInferredColumns(prior, prior_inferred, side->ids), 1);
  return side;
}

VisibilityMismatchEvaluator::VisibilityMismatchEvaluator(const VisibilityMap& user,
                                                         const VisibilityMap& user_inferred,
                                                         const VisibilityMap& prior,
                                                         const VisibilityMap& prior_inferred,
                                                         double h_threshold)
    : VisibilityMismatchEvaluator(CompileRayUser(user, user_inferred),
                                  CompileRayPrior(prior, prior_inferred), h_threshold) {}

VisibilityMismatchEvaluator::VisibilityMismatchEvaluator(std::shared_ptr<const RayUserSide> user,
                                                         std::shared_ptr<const RayPriorSide> prior,
                                                         double h_threshold)
    : ray_user_(std::move(user)), ray_prior_(std::move(prior)), threshold_(h_threshold) {
  FLEETMAP_CHECK(ray_user_ != nullptr && ray_prior_ != nullptr, "a ray side is missing");
  FLEETMAP_CHECK(ray_user_->of_hex_side_m == ray_prior_->of_hex_side_m,
                 "maps of different hex sizes");
  user_ = &ray_user_->map;
  table_ = ray_user_->table;
  prior_ = ray_prior_->table;
  AllocateScratch(prior_->x.size());
}

void VisibilityMismatchEvaluator::AllocateScratch(std::size_t num_prior_cells) {
  rows_.resize(num_prior_cells);
  landed_.resize(user_->num_cells() + 1);
  shared_.resize(num_prior_cells + 1);
  scratch_.slots.assign(user_->num_cells(), Slot{});
}

std::size_t VisibilityMismatchEvaluator::PairColumns(std::span<const Association> associations) {
  // Columns of the associations present in both maps; the others have no
  // evidence on at least one side and never take part.
  std::vector<int>& user_cols = scratch_.user_cols;  // reused: no allocation per candidate
  std::vector<int>& prior_cols = scratch_.prior_cols;
  user_cols.clear();
  prior_cols.clear();
  scratch_.user_inferred_cols.clear();
  scratch_.prior_inferred_cols.clear();
  std::vector<std::int16_t>& flipped = scratch_.flipped;
  flipped.clear();
  // Usually unseen by the base rates of the observed counters (an id a map
  // holds no column for has a rate of 1, as UsuallyUnseenPairs has it).
  const auto flip = [&](int user_col, int prior_col) {
    const double user_share = user_col < 0 ? 1.0 : table_->seen_share[user_col];
    const double prior_share = prior_col < 0 ? 1.0 : prior_->seen_share[prior_col];
    flipped.push_back(base_rate_ && UsuallyUnseen(user_share, prior_share) ? -1 : 0);
  };
  for (const Association& a : associations) {
    if (ray_user_ == nullptr) {
      const auto u = table_->column.find(a.user_id);
      const auto p = prior_->column.find(a.prior_id);
      if (u == table_->column.end() || p == prior_->column.end()) continue;
      user_cols.push_back(u->second);
      prior_cols.push_back(p->second);
      flip(u->second, p->second);
      continue;
    }
    const int uo = InferredMapColumn(*table_, ray_user_->ids, a.user_id, false);
    const int ui = InferredMapColumn(*table_, ray_user_->ids, a.user_id, true);
    const int po = InferredMapColumn(*prior_, ray_prior_->ids, a.prior_id, false);
    const int pi = InferredMapColumn(*prior_, ray_prior_->ids, a.prior_id, true);
    // A pair takes part only where one side observed and the other has a ratio.
    if ((uo < 0 && po < 0) || (uo < 0 && ui < 0) || (po < 0 && pi < 0)) continue;
    const auto or_none = [](int column, const Table& table) {
      return column >= 0 ? column : static_cast<int>(table.column.size());  // the spare column
    };
    user_cols.push_back(or_none(uo, *table_));
    scratch_.user_inferred_cols.push_back(or_none(ui, *table_));
    prior_cols.push_back(or_none(po, *prior_));
    scratch_.prior_inferred_cols.push_back(or_none(pi, *prior_));
    flip(uo, po);
  }
  flipped.resize(RoundUpToLanes(user_cols.size()), 0);
  return user_cols.size();
}

VisibilityMismatch VisibilityMismatchEvaluator::Evaluate(
    const Rigid2d& user_from_prior, std::span<const Association> associations) {
  const std::size_t num_pairs = PairColumns(associations);
  VisibilityMismatch result;
  if (num_pairs == 0 || user_->empty()) return result;
  PlanGather(scratch_.user_cols, user_plan_);
  PlanGather(scratch_.prior_cols, prior_plan_);
  if (ray_user_ != nullptr) {
    PlanGather(scratch_.user_inferred_cols, user_inferred_plan_);
    PlanGather(scratch_.prior_inferred_cols, prior_inferred_plan_);
  }

  // Pass 1 (step 2): move every prior hexagon centre onto the fixed grid.
  const CellMover mover(user_->grid(), user_from_prior);
  const std::size_t num_prior = prior_->x.size();
  if (table_->dense) {
    const DenseLanding landing{.x = prior_->x.data(),
                               .y = prior_->y.data(),
                               .n = num_prior,
                               .q0 = table_->q0,
                               .r0 = table_->r0,
                               .width_q = static_cast<std::uint32_t>(table_->width_q),
                               .width_r = static_cast<std::uint32_t>(table_->width_r)};
    LandDense(landing, mover, rows_.data());
  }
  // The user row each prior hexagon lands in (-1: none), and how many prior
  // hexagons land in each user hexagon (at most 3: a hexagon's diameter is 2
  // sides and neighbouring centres are sqrt(3) sides apart, so three fit only
  // on its vertices). Without branches: slot 0 counts the ones landing
  // nowhere, and is cleared after.
  std::uint8_t* const landed = landed_.data();  // locals: a byte store aliases anything
  std::int32_t* const rows = rows_.data();
  std::fill(landed, landed + landed_.size(), std::uint8_t{0});
  if (table_->dense) {
    const std::int32_t* const index = table_->dense_index.data();
    for (std::size_t i = 0; i < num_prior; ++i) {
      const std::int32_t row = index[rows[i]];  // rows holds the dense slots here
      rows[i] = row;
      ++landed[row + 1];
    }
  } else {
    for (std::size_t i = 0; i < num_prior; ++i) {
      const auto row = static_cast<std::int32_t>(
          user_->IndexOf(CellKey(mover.Land(prior_->x[i], prior_->y[i]))));
      rows[i] = row;
      ++landed[row + 1];
    }
  }
  landed[0] = 0;  // the ones landing nowhere (a byte that may have wrapped) share nothing

  // Pass 2 (step 3): compare where one prior hexagon landed.
  const Landings landings{
      .rows = rows_.data(),
      .n = num_prior,
      .landed = landed_.data(),
      .user_h = table_->h.data() + table_->stride,
      .user_stride = table_->stride,
      .prior_h = prior_->h.data(),
      .prior_stride = prior_->stride,
      .user_plan = &user_plan_,
      .prior_plan = &prior_plan_,
      .threshold = &threshold_,
      .flipped = scratch_.flipped.data(),
      .user_inferred_plan = ray_user_ != nullptr ? &user_inferred_plan_ : nullptr,
      .prior_inferred_plan = ray_user_ != nullptr ? &prior_inferred_plan_ : nullptr};
  std::size_t num_shared = 0;
  Tally tally = CompareLandings(landings, shared_.data(), num_shared);

  // Where several landed: counters accumulated (3.3.2) per user hexagon in
  // source order, as the transform adds them, whole rows of the prior table
  // at a time (contiguous, vectorized; padding columns stay (0, 0), which is
  // kNoEvidence), then compared through the prior plan like single rows.
  if (++scratch_.epoch == 0) {  // wrapped: clear the slots once every 2^32 candidates
    std::fill(scratch_.slots.begin(), scratch_.slots.end(), Slot{});
    scratch_.epoch = 1;
  }
  const std::size_t stride = prior_->stride;
  scratch_.collided.clear();
  scratch_.targets.resize(num_shared);
  for (std::size_t s = 0; s < num_shared; ++s) {
    const auto row = static_cast<std::uint32_t>(rows_[shared_[s]]);
    Slot& slot = scratch_.slots[row];
    if (slot.epoch != scratch_.epoch) {
      slot = {scratch_.epoch, static_cast<std::uint32_t>(scratch_.collided.size() * stride)};
      scratch_.collided.push_back(row);
    }
    scratch_.targets[s] = slot.accumulated;
  }
  scratch_.seen.assign(scratch_.collided.size() * stride, 0.0);
  scratch_.not_seen.assign(scratch_.collided.size() * stride, 0.0);
  const AccumulatedRows rows_to_add{.seen = prior_->seen.data(),
                                    .not_seen = prior_->not_seen.data(),
                                    .stride = stride,
                                    .sources = shared_.data(),
                                    .targets = scratch_.targets.data(),
                                    .n = num_shared};
  AccumulateRows(rows_to_add, scratch_.seen.data(), scratch_.not_seen.data());
  scratch_.ratios.resize(scratch_.seen.size());
  FixedHexRatios(scratch_.seen.data(), scratch_.not_seen.data(), scratch_.seen.size(),
                 scratch_.ratios.data());
  const Tally accumulated = CompareAccumulated(landings, scratch_.collided, scratch_.ratios.data());

  result.n_common = tally.n_common + accumulated.n_common;
  result.n_marked = tally.n_marked + accumulated.n_marked;
  result.n_informative = tally.n_informative + accumulated.n_informative;
  // Without rays every compared hexagon is observed (VisibilityMismatch::n_observed).
  result.n_observed =
      ray_user_ != nullptr ? tally.n_observed + accumulated.n_observed : result.n_common;
  return result;
}

}  // namespace fleetmap

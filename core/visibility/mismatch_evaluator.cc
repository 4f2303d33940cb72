#include "core/visibility/mismatch_evaluator.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>

#include "core/common/result.h"
#include "core/hexgrid/cell_mover.h"

#if defined(__SSE2__)
#include <emmintrin.h>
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
        marked_from(RatioLanes{} + static_cast<std::uint16_t>(threshold.marked_from)),
        informative_below(RatioLanes{} + static_cast<std::uint16_t>(threshold.informative_below)) {}
  RatioLanes none, marked_from, informative_below;
};

struct LaneComparison {
  LaneMask takes_part{}, marked{}, informative{};

  // Pairs of the lanes in valid (all by default).
  FLEETMAP_INLINE void Add(RatioLanes u, RatioLanes p, const LaneRule& rule,
                           LaneMask valid = LaneMask{} - 1) {
    const LaneMask takes = (u != rule.none) & (p != rule.none) & valid;
    const RatioLanes smaller = u < p ? u : p;  // pminuw/pmaxuw from SSE4.1 on
    const RatioLanes larger = u < p ? p : u;
    takes_part |= takes;
    marked |= takes & (larger - smaller >= rule.marked_from);
    informative |= takes & (smaller < rule.informative_below);
  }
};

struct Tally {
  int n_common = 0, n_marked = 0, n_informative = 0;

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
  }
};

// Pass 1 over a dense user index: the user row each moved prior centre
// lands in, or -1, landed as CellMover lands it. Written so that GCC
// vectorizes it (4 centres per AVX2 operation; the file is compiled with
// -fno-trapping-math, which lets it if-convert without changing a result).
struct DenseLanding {
  const double* x;
  const double* y;
  std::size_t n;
  std::int32_t q0, r0;
  std::uint32_t width_q, width_r;
  const std::int32_t* index;  // width_q * width_r rows, then the sentinel -1
};

FLEETMAP_MULTIVERSION void LandDense(const DenseLanding& in, const CellMover& mover_ref,
                                     std::int32_t* __restrict rows) {
  const CellMover mover = mover_ref;  // local copies: no aliasing with rows
  const DenseLanding d = in;
  for (std::size_t i = 0; i < d.n; ++i) {
    const HexCell cell = mover.Land(d.x[i], d.y[i]);
    // Unsigned differences: out-of-box cells on either side compare large.
    const std::uint32_t dq = static_cast<std::uint32_t>(cell.q) - static_cast<std::uint32_t>(d.q0);
    const std::uint32_t dr = static_cast<std::uint32_t>(cell.r) - static_cast<std::uint32_t>(d.r0);
    const bool inside = (dq < d.width_q) & (dr < d.width_r);
    // Outside: the sentinel (an unconditional gather).
    const auto at = static_cast<std::int32_t>(inside ? dq * d.width_r + dr : d.width_q * d.width_r);
    rows[i] = d.index[at];
  }
}

// Pass 2: eq. 3.14 for every user hexagon with a single prior hexagon,
// without unpredictable branches: every prior hexagon is compared against
// the user hexagon it lands in (user row 0 where it lands nowhere), and the
// result counts only where it lands alone; the ones that share their landing
// hexagon are listed in shared (in source order) instead.
struct Landings {
  const std::int32_t* rows;  // user row per prior hexagon, -1: none
  std::size_t n;
  const std::uint8_t* landed;  // prior hexagons per user row, at row + 1
  const FixedRatio* user_h;
  std::size_t user_stride;
  const FixedRatio* prior_h;
  std::size_t prior_stride;
  const GatherPlan* user_plan;
  const GatherPlan* prior_plan;
  const FixedThreshold* threshold;
};

// kOneStep: both plans are one step (a single group of <= 8 pairs reading
// one 8-column chunk per side, the usual case), held in registers.
template <bool kOneStep>
FLEETMAP_INLINE Tally CompareLoop(const Landings& d, std::uint32_t* __restrict shared,
                                  std::size_t& num_shared) {
  const LaneRule rule(*d.threshold);
  const int num_groups = static_cast<int>(d.user_plan->group_begin.size()) - 1;
  const LaneStep user_step(d.user_plan->steps.front());
  const LaneStep prior_step(d.prior_plan->steps.front());
  Tally tally;
  std::size_t n_shared = 0;
  for (std::size_t i = 0; i < d.n; ++i) {
    const std::int32_t row = d.rows[i];
    const bool lands = row >= 0;
    const bool shares = d.landed[row + 1] > 1;
    shared[n_shared] = static_cast<std::uint32_t>(i);
    n_shared += lands & shares;
    const FixedRatio* user_row =
        d.user_h + static_cast<std::size_t>(lands ? row : 0) * d.user_stride;
    const FixedRatio* prior_row = d.prior_h + i * d.prior_stride;
    LaneComparison comparison;
    if constexpr (kOneStep) {  // both steps select the lanes of the pairs
      comparison.Add(Shuffled(user_row, user_step), Shuffled(prior_row, prior_step), rule,
                     user_step.select);
    } else {
      for (int g = 0; g < num_groups; ++g) {
        comparison.Add(Gather(user_row, *d.user_plan, g), Gather(prior_row, *d.prior_plan, g),
                       rule);
      }
    }
    tally.Count(comparison, lands & !shares);
  }
  num_shared = n_shared;
  return tally;
}

// shared needs room for n + 1 entries.
FLEETMAP_MULTIVERSION Tally CompareLandings(const Landings& d, std::uint32_t* shared,
                                            std::size_t& num_shared) {
  const bool one_step = d.user_plan->steps.size() == 1 && d.prior_plan->steps.size() == 1;
  return one_step ? CompareLoop<true>(d, shared, num_shared)
                  : CompareLoop<false>(d, shared, num_shared);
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
    LaneComparison comparison;
    for (int g = 0; g < num_groups; ++g) {
      comparison.Add(Gather(user_row, *d.user_plan, g), Gather(prior_row, *d.prior_plan, g), rule);
    }
    tally.Count(comparison, true);
  }
  return tally;
}

}  // namespace

VisibilityMismatchEvaluator::VisibilityMismatchEvaluator(const VisibilityMap& user,
                                                         const VisibilityMap& prior,
                                                         double h_threshold)
    : user_(user), threshold_(h_threshold) {
  FLEETMAP_CHECK(user.hex_side_m() == prior.hex_side_m(), "maps of different hex sizes");

  user_column_ = ColumnsOf(user);
  user_stride_ = RoundUpToLanes(user_column_.size());
  user_h_.resize(user.num_cells() * user_stride_);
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
    std::vector<double> seen(user_h_.size(), 0.0), not_seen(user_h_.size(), 0.0);
    ForEachColumn(user, user_column_, false, [&](std::size_t i, int column, const TxCounters& t) {
      seen[i * user_stride_ + column] = t.seen;
      not_seen[i * user_stride_ + column] = t.not_seen;
    });
    FixedHexRatios(seen.data(), not_seen.data(), seen.size(), user_h_.data());
  }
  // A dense index when the bounding box is not much larger than the map.
  const std::int64_t area = (q_max - q_min + 1) * (r_max - r_min + 1);
  if (!user.empty() && area <= 4 * static_cast<std::int64_t>(user.num_cells()) + 4096) {
    dense_ = true;
    q0_ = static_cast<std::int32_t>(q_min);
    r0_ = static_cast<std::int32_t>(r_min);
    width_q_ = static_cast<std::int32_t>(q_max - q_min + 1);
    width_r_ = static_cast<std::int32_t>(r_max - r_min + 1);
    dense_index_.assign(static_cast<std::size_t>(area) + 1, -1);  // + the sentinel
    for (std::size_t i = 0; i < user.num_cells(); ++i) {
      const HexCell c = user.cells()[i].cell;
      dense_index_[static_cast<std::size_t>(c.q - q0_) * width_r_ + (c.r - r0_)] =
          static_cast<std::int32_t>(i);
    }
  }

  prior_column_ = ColumnsOf(prior);
  prior_stride_ = RoundUpToLanes(prior_column_.size());
  prior_x_.reserve(prior.num_cells());
  prior_y_.reserve(prior.num_cells());
  prior_seen_.assign(prior.num_cells() * prior_stride_, 0.0);
  prior_not_seen_.assign(prior.num_cells() * prior_stride_, 0.0);
  prior_h_.resize(prior.num_cells() * prior_stride_);
  for (const VisibilityMap::Cell& cell : prior.cells()) {
    // The same centres TransformVisibilityMap moves.
    const Eigen::Vector2d centre = prior.grid().CellCenter(cell.cell);
    prior_x_.push_back(centre.x());
    prior_y_.push_back(centre.y());
  }
  ForEachColumn(prior, prior_column_, false, [&](std::size_t i, int column, const TxCounters& t) {
    prior_seen_[i * prior_stride_ + column] = t.seen;
    prior_not_seen_[i * prior_stride_ + column] = t.not_seen;
  });
  FixedHexRatios(prior_seen_.data(), prior_not_seen_.data(), prior_seen_.size(), prior_h_.data());
  rows_.resize(prior.num_cells());
  landed_.resize(user.num_cells() + 1);
  shared_.resize(prior.num_cells() + 1);
  scratch_.slots.assign(user.num_cells(), Slot{});
}

VisibilityMismatch VisibilityMismatchEvaluator::Evaluate(
    const Rigid2d& user_from_prior, std::span<const Association> associations) {
  // Columns of the associations present in both maps; the others have no
  // evidence on at least one side and never take part.
  std::vector<int>& user_cols = scratch_.user_cols;  // reused: no allocation per candidate
  std::vector<int>& prior_cols = scratch_.prior_cols;
  user_cols.clear();
  prior_cols.clear();
  for (const Association& a : associations) {
    const auto u = user_column_.find(a.user_id);
    const auto p = prior_column_.find(a.prior_id);
    if (u == user_column_.end() || p == prior_column_.end()) continue;
    user_cols.push_back(u->second);
    prior_cols.push_back(p->second);
  }
  const std::size_t num_pairs = user_cols.size();
  VisibilityMismatch result;
  if (num_pairs == 0 || user_.empty()) return result;
  PlanGather(user_cols, user_plan_);
  PlanGather(prior_cols, prior_plan_);

  // Pass 1 (step 2): move every prior hexagon centre onto the fixed grid.
  const CellMover mover(user_.grid(), user_from_prior);
  const std::size_t num_prior = prior_x_.size();
  if (dense_) {
    const DenseLanding landing{.x = prior_x_.data(),
                               .y = prior_y_.data(),
                               .n = num_prior,
                               .q0 = q0_,
                               .r0 = r0_,
                               .width_q = static_cast<std::uint32_t>(width_q_),
                               .width_r = static_cast<std::uint32_t>(width_r_),
                               .index = dense_index_.data()};
    LandDense(landing, mover, rows_.data());
  } else {
    for (std::size_t i = 0; i < num_prior; ++i) {
      rows_[i] =
          static_cast<std::int32_t>(user_.IndexOf(CellKey(mover.Land(prior_x_[i], prior_y_[i]))));
    }
  }
  // How many prior hexagons land in each user hexagon (at most 3: a
  // hexagon's diameter is 2 sides and neighbouring centres are sqrt(3) sides
  // apart, so three fit only on its vertices). Without branches; slot 0
  // counts the ones landing nowhere.
  std::uint8_t* const landed = landed_.data();  // locals: a byte store aliases anything
  const std::int32_t* const rows = rows_.data();
  std::fill(landed, landed + landed_.size(), std::uint8_t{0});
  for (std::size_t i = 0; i < num_prior; ++i) ++landed[rows[i] + 1];

  // Pass 2 (step 3): compare where one prior hexagon landed.
  const Landings landings{.rows = rows_.data(),
                          .n = num_prior,
                          .landed = landed_.data(),
                          .user_h = user_h_.data(),
                          .user_stride = user_stride_,
                          .prior_h = prior_h_.data(),
                          .prior_stride = prior_stride_,
                          .user_plan = &user_plan_,
                          .prior_plan = &prior_plan_,
                          .threshold = &threshold_};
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
  const std::size_t stride = prior_stride_;
  scratch_.collided.clear();
  scratch_.seen.clear();
  scratch_.not_seen.clear();
  for (std::size_t s = 0; s < num_shared; ++s) {
    const std::uint32_t i = shared_[s];
    if (s + 16 < num_shared) {
      __builtin_prefetch(&prior_seen_[shared_[s + 16] * stride]);
      __builtin_prefetch(&prior_not_seen_[shared_[s + 16] * stride]);
    }
    const auto row = static_cast<std::uint32_t>(rows_[i]);
    Slot& slot = scratch_.slots[row];
    if (slot.epoch != scratch_.epoch) {
      slot = {scratch_.epoch, static_cast<std::uint32_t>(scratch_.seen.size())};
      scratch_.collided.push_back(row);
      scratch_.seen.resize(scratch_.seen.size() + stride, 0.0);
      scratch_.not_seen.resize(scratch_.not_seen.size() + stride, 0.0);
    }
    double* __restrict seen = &scratch_.seen[slot.accumulated];
    double* __restrict not_seen = &scratch_.not_seen[slot.accumulated];
    const double* __restrict add_seen = &prior_seen_[i * stride];
    const double* __restrict add_not_seen = &prior_not_seen_[i * stride];
    for (std::size_t c = 0; c < stride; ++c) {
      seen[c] += add_seen[c];
      not_seen[c] += add_not_seen[c];
    }
  }
  scratch_.ratios.resize(scratch_.seen.size());
  FixedHexRatios(scratch_.seen.data(), scratch_.not_seen.data(), scratch_.seen.size(),
                 scratch_.ratios.data());
  const Tally accumulated = CompareAccumulated(landings, scratch_.collided, scratch_.ratios.data());

  result.n_common = tally.n_common + accumulated.n_common;
  result.n_marked = tally.n_marked + accumulated.n_marked;
  result.n_informative = tally.n_informative + accumulated.n_informative;
  return result;
}

}  // namespace fleetmap

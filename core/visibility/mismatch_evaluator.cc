#include "core/visibility/mismatch_evaluator.h"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "core/common/result.h"

namespace fleetmap {
namespace {

// Eight fixed-point ratios, one per lane, and a lane mask (GCC/Clang vector
// extensions: SSE2 on x86-64, NEON on AArch64, plain code elsewhere).
constexpr std::size_t kLanes = 8;
using RatioLanes = std::uint16_t __attribute__((vector_size(16)));
using LaneMask = std::int16_t __attribute__((vector_size(16)));

bool AnyLane(LaneMask mask) {
  std::uint64_t words[2];
  std::memcpy(words, &mask, sizeof words);
  return (words[0] | words[1]) != 0;
}

// Assigns a dense column to every transmitter id present in the map.
absl::flat_hash_map<TransmitterId, int> ColumnsOf(const VisibilityMap& map) {
  absl::flat_hash_map<TransmitterId, int> columns;
  for (const VisibilityMap::Cell& cell : map.cells()) {
    for (const TxCounters& t : cell.counters) {
      columns.try_emplace(t.id, static_cast<int>(columns.size()));
    }
  }
  return columns;
}

}  // namespace

VisibilityMismatchEvaluator::VisibilityMismatchEvaluator(const VisibilityMap& user,
                                                         const VisibilityMap& prior,
                                                         double h_threshold)
    : user_(user), threshold_(h_threshold) {
  FLEETMAP_CHECK(user.hex_side_m() == prior.hex_side_m(), "maps of different hex sizes");

  user_column_ = ColumnsOf(user);
  num_user_columns_ = static_cast<int>(user_column_.size()) + 1;
  user_h_.assign(user.num_cells() * num_user_columns_, kNoEvidence);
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
    for (const TxCounters& t : user.cells()[i].counters) {
      user_h_[i * num_user_columns_ + user_column_.at(t.id)] = FixedHexRatio(t.seen, t.not_seen);
    }
  }
  // A dense index when the bounding box is not much larger than the map.
  const std::int64_t area = (q_max - q_min + 1) * (r_max - r_min + 1);
  if (area <= 4 * static_cast<std::int64_t>(user.num_cells()) + 4096) {
    dense_ = true;
    q0_ = q_min;
    r0_ = r_min;
    width_q_ = q_max - q_min + 1;
    width_r_ = r_max - r_min + 1;
    dense_index_.assign(static_cast<std::size_t>(std::max<std::int64_t>(area, 0)), -1);
    for (std::size_t i = 0; i < user.num_cells(); ++i) {
      const HexCell c = user.cells()[i].cell;
      dense_index_[(c.q - q0_) * width_r_ + (c.r - r0_)] = static_cast<std::int32_t>(i);
    }
  }

  prior_column_ = ColumnsOf(prior);
  num_prior_columns_ = static_cast<int>(prior_column_.size()) + 1;
  prior_x_.reserve(prior.num_cells());
  prior_y_.reserve(prior.num_cells());
  prior_counts_.assign(prior.num_cells() * num_prior_columns_ * 2, 0.0);
  prior_h_.assign(prior.num_cells() * num_prior_columns_, kNoEvidence);
  for (std::size_t i = 0; i < prior.num_cells(); ++i) {
    // The same centres TransformVisibilityMap moves.
    const Eigen::Vector2d centre = prior.grid().CellCenter(prior.cells()[i].cell);
    prior_x_.push_back(centre.x());
    prior_y_.push_back(centre.y());
    for (const TxCounters& t : prior.cells()[i].counters) {
      const std::size_t column = i * num_prior_columns_ + prior_column_.at(t.id);
      prior_counts_[2 * column] = t.seen;
      prior_counts_[2 * column + 1] = t.not_seen;
      prior_h_[column] = FixedHexRatio(t.seen, t.not_seen);
    }
  }
  slots_.assign(user.num_cells(), Slot{});
}

VisibilityMismatch VisibilityMismatchEvaluator::Evaluate(
    const Rigid2d& user_from_prior, std::span<const Association> associations) {
  // Columns of the associations present in both maps; the others have no
  // evidence on at least one side and never take part. Padded to whole
  // lanes with pairs of the kNoEvidence columns.
  std::vector<int> user_cols;
  std::vector<int> prior_cols;
  for (const Association& a : associations) {
    const auto u = user_column_.find(a.user_id);
    const auto p = prior_column_.find(a.prior_id);
    if (u == user_column_.end() || p == prior_column_.end()) continue;
    user_cols.push_back(u->second);
    prior_cols.push_back(p->second);
  }
  const std::size_t num_pairs = user_cols.size();
  VisibilityMismatch result;
  if (num_pairs == 0) return result;
  const std::size_t num_lanes = (num_pairs + kLanes - 1) / kLanes * kLanes;
  user_cols.resize(num_lanes, num_user_columns_ - 1);
  prior_cols.resize(num_lanes, num_prior_columns_ - 1);

  if (++epoch_ == 0) {  // wrapped: clear the slots once every 2^32 candidates
    std::fill(slots_.begin(), slots_.end(), Slot{});
    epoch_ = 1;
  }
  collided_.clear();
  accumulated_.clear();

  // Eq. 3.14 for a user hexagon against the single prior hexagon i: the rule
  // of HexagonComparison::AddPair, eight pairs at a time.
  const int* const user_col = user_cols.data();
  const int* const prior_col = prior_cols.data();
  const RatioLanes none = RatioLanes{} + kNoEvidence;
  const RatioLanes marked_from = RatioLanes{} + static_cast<std::uint16_t>(threshold_.marked_from);
  const RatioLanes informative_below =
      RatioLanes{} + static_cast<std::uint16_t>(threshold_.informative_below);
  const auto compare_single = [&](std::int64_t row, std::size_t i) {
    const FixedRatio* user_h = &user_h_[static_cast<std::size_t>(row) * num_user_columns_];
    const FixedRatio* prior_h = &prior_h_[i * num_prior_columns_];
    LaneMask takes_part{}, marked{}, informative{};
    for (std::size_t k = 0; k < num_lanes; k += kLanes) {
      const int* uc = user_col + k;
      const int* pc = prior_col + k;
      const RatioLanes u = {user_h[uc[0]], user_h[uc[1]], user_h[uc[2]], user_h[uc[3]],
                            user_h[uc[4]], user_h[uc[5]], user_h[uc[6]], user_h[uc[7]]};
      const RatioLanes p = {prior_h[pc[0]], prior_h[pc[1]], prior_h[pc[2]], prior_h[pc[3]],
                            prior_h[pc[4]], prior_h[pc[5]], prior_h[pc[6]], prior_h[pc[7]]};
      const LaneMask takes = (u != none) & (p != none);
      const RatioLanes difference = u > p ? u - p : p - u;
      const RatioLanes smaller = u > p ? p : u;
      takes_part |= takes;
      marked |= takes & (difference >= marked_from);
      informative |= takes & (smaller < informative_below);
    }
    HexagonComparison hexagon;
    hexagon.compared = AnyLane(takes_part);
    hexagon.marked = AnyLane(marked);
    hexagon.informative = AnyLane(informative);
    return hexagon;
  };
  int n_common = 0, n_marked = 0, n_informative = 0;
  const auto count = [&](const HexagonComparison& hexagon, int sign) {
    n_common += sign * hexagon.compared;
    n_marked += sign * (hexagon.compared & hexagon.marked);
    n_informative += sign * (hexagon.compared & hexagon.informative);
  };

  // Step 2: move every prior hexagon centre onto the fixed grid (as
  // Rigid2d * point computes it) and compare it where it lands.
  const HexGrid& grid = user_.grid();
  const Eigen::Matrix2d& rot = user_from_prior.rotation();
  const double r00 = rot(0, 0), r01 = rot(0, 1), r10 = rot(1, 0), r11 = rot(1, 1);
  const double tx = user_from_prior.translation().x();
  const double ty = user_from_prior.translation().y();
  const std::size_t num_prior = prior_x_.size();
  for (std::size_t i = 0; i < num_prior; ++i) {
    const double x = r00 * prior_x_[i] + r01 * prior_y_[i] + tx;
    const double y = r10 * prior_x_[i] + r11 * prior_y_[i] + ty;
    const std::int64_t row = UserRow(grid.PointToCell(x, y));
    if (row < 0) continue;
    Slot& slot = slots_[row];
    if (slot.epoch != epoch_) {
      slot = {epoch_, static_cast<std::int32_t>(i)};
      count(compare_single(row, i), +1);
      continue;
    }
    // A second prior hexagon lands here: take the comparison back and
    // accumulate the counters instead (3.3.2).
    if (slot.source >= 0) {
      count(compare_single(row, static_cast<std::size_t>(slot.source)), -1);
      const double* first =
          &prior_counts_[static_cast<std::size_t>(slot.source) * num_prior_columns_ * 2];
      slot.source = -1 - static_cast<std::int32_t>(accumulated_.size());
      collided_.push_back(static_cast<std::uint32_t>(row));
      for (std::size_t k = 0; k < num_pairs; ++k) {
        accumulated_.push_back(first[2 * prior_cols[k]]);
        accumulated_.push_back(first[2 * prior_cols[k] + 1]);
      }
    }
    double* acc = &accumulated_[-1 - slot.source];
    const double* counts = &prior_counts_[i * num_prior_columns_ * 2];
    for (std::size_t k = 0; k < num_pairs; ++k) {
      acc[2 * k] += counts[2 * prior_cols[k]];
      acc[2 * k + 1] += counts[2 * prior_cols[k] + 1];
    }
  }

  // Step 3 for the hexagons with accumulated counters (eqs. 3.11, 3.14).
  for (const std::uint32_t row : collided_) {
    const FixedRatio* user_h = &user_h_[static_cast<std::size_t>(row) * num_user_columns_];
    const double* acc = &accumulated_[-1 - slots_[row].source];
    HexagonComparison hexagon;
    for (std::size_t k = 0; k < num_pairs; ++k) {
      hexagon.AddPair(user_h[user_cols[k]], FixedHexRatio(acc[2 * k], acc[2 * k + 1]), threshold_);
    }
    count(hexagon, +1);
  }
  result.n_common = n_common;
  result.n_marked = n_marked;
  result.n_informative = n_informative;
  return result;
}

}  // namespace fleetmap

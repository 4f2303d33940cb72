#include "core/visibility/mismatch_evaluator.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/common/result.h"

namespace fleetmap {
namespace {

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
    : user_(user), prior_(prior), h_threshold_(h_threshold) {
  FLEETMAP_CHECK(user.hex_side_m() == prior.hex_side_m(), "maps of different hex sizes");
  constexpr double kNoEvidence = std::numeric_limits<double>::quiet_NaN();

  user_column_ = ColumnsOf(user);
  num_user_columns_ = static_cast<int>(user_column_.size());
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
      if (t.seen + t.not_seen <= 0.0) continue;
      user_h_[i * num_user_columns_ + user_column_.at(t.id)] = HexRatio(t.seen, t.not_seen);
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
  num_prior_columns_ = static_cast<int>(prior_column_.size());
  prior_cells_.reserve(prior.num_cells());
  prior_counts_.assign(prior.num_cells() * num_prior_columns_ * 2, 0.0);
  prior_h_.assign(prior.num_cells() * num_prior_columns_, kNoEvidence);
  for (std::size_t i = 0; i < prior.num_cells(); ++i) {
    prior_cells_.push_back(prior.cells()[i].cell);
    for (const TxCounters& t : prior.cells()[i].counters) {
      const std::size_t column = i * num_prior_columns_ + prior_column_.at(t.id);
      prior_counts_[2 * column] = t.seen;
      prior_counts_[2 * column + 1] = t.not_seen;
      if (t.seen + t.not_seen > 0.0) prior_h_[column] = HexRatio(t.seen, t.not_seen);
    }
  }
  stamp_.assign(user.num_cells(), 0);
  source_.assign(user.num_cells(), 0);
  collision_.assign(user.num_cells(), -1);
}

VisibilityMismatch VisibilityMismatchEvaluator::Evaluate(
    const Rigid2d& user_from_prior, std::span<const Association> associations) {
  // Columns of the associations present in both maps; the others have no
  // evidence on at least one side and never take part.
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

  if (++epoch_ == 0) {  // wrapped: clear stamps once every 2^32 candidates
    std::fill(stamp_.begin(), stamp_.end(), 0);
    epoch_ = 1;
  }
  touched_.clear();
  accumulated_.clear();

  // Step 2: move every prior hexagon centre onto the fixed grid.
  const HexGrid& grid = user_.grid();
  const Eigen::Matrix2d& rot = user_from_prior.rotation();
  const double r00 = rot(0, 0), r01 = rot(0, 1), r10 = rot(1, 0), r11 = rot(1, 1);
  const double tx = user_from_prior.translation().x();
  const double ty = user_from_prior.translation().y();
  const std::size_t num_prior = prior_cells_.size();
  for (std::size_t i = 0; i < num_prior; ++i) {
    const Eigen::Vector2d c = grid.CellCenter(prior_cells_[i]);
    const double x = r00 * c.x() + r01 * c.y() + tx;
    const double y = r10 * c.x() + r11 * c.y() + ty;
    const std::int64_t row = UserRow(grid.PointToCell(x, y));
    if (row < 0) continue;
    if (stamp_[row] != epoch_) {
      stamp_[row] = epoch_;
      source_[row] = static_cast<std::uint32_t>(i);
      collision_[row] = -1;
      touched_.push_back(static_cast<std::uint32_t>(row));
      continue;
    }
    // A second prior hexagon lands here: accumulate counters (eq. 3.3.2).
    if (collision_[row] < 0) {
      collision_[row] = static_cast<std::int32_t>(accumulated_.size());
      const double* first = &prior_counts_[source_[row] * num_prior_columns_ * 2];
      for (std::size_t k = 0; k < num_pairs; ++k) {
        accumulated_.push_back(first[2 * prior_cols[k]]);
        accumulated_.push_back(first[2 * prior_cols[k] + 1]);
      }
    }
    double* acc = &accumulated_[collision_[row]];
    const double* counts = &prior_counts_[i * num_prior_columns_ * 2];
    for (std::size_t k = 0; k < num_pairs; ++k) {
      acc[2 * k] += counts[2 * prior_cols[k]];
      acc[2 * k + 1] += counts[2 * prior_cols[k] + 1];
    }
  }

  // Step 3: compare the common hexagons (eqs. 3.11, 3.14).
  for (const std::uint32_t row : touched_) {
    const double* user_h = &user_h_[static_cast<std::size_t>(row) * num_user_columns_];
    bool compared = false;
    bool marked = false;
    bool informative = false;
    const double seen_everywhere = 1.0 - h_threshold_;
    if (collision_[row] < 0) {
      const double* prior_h =
          &prior_h_[static_cast<std::size_t>(source_[row]) * num_prior_columns_];
      for (std::size_t k = 0; k < num_pairs; ++k) {
        const double hu = user_h[user_cols[k]];
        const double hp = prior_h[prior_cols[k]];
        const bool takes_part = !std::isnan(hu) && !std::isnan(hp);
        compared |= takes_part;
        marked |= takes_part && !(std::abs(hu - hp) < h_threshold_);
        informative |= takes_part && std::min(hu, hp) < seen_everywhere;
      }
    } else {
      const double* acc = &accumulated_[collision_[row]];
      for (std::size_t k = 0; k < num_pairs; ++k) {
        const double hu = user_h[user_cols[k]];
        const double seen = acc[2 * k];
        const double not_seen = acc[2 * k + 1];
        if (std::isnan(hu) || seen + not_seen <= 0.0) continue;
        compared = true;
        const double hp = HexRatio(seen, not_seen);
        marked |= !(std::abs(hu - hp) < h_threshold_);
        informative |= std::min(hu, hp) < seen_everywhere;
      }
    }
    if (compared) {
      ++result.n_common;
      if (marked) ++result.n_marked;
      if (informative) ++result.n_informative;
    }
  }
  return result;
}

}  // namespace fleetmap

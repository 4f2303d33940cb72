#include "core/visibility/mismatch_evaluator.h"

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

  user_column_ = ColumnsOf(user);
  num_user_columns_ = static_cast<int>(user_column_.size());
  user_h_.assign(user.num_cells() * num_user_columns_, std::numeric_limits<double>::quiet_NaN());
  for (std::size_t i = 0; i < user.num_cells(); ++i) {
    for (const TxCounters& t : user.cells()[i].counters) {
      if (t.seen + t.not_seen <= 0.0) continue;
      user_h_[i * num_user_columns_ + user_column_.at(t.id)] = HexRatio(t.seen, t.not_seen);
    }
  }

  prior_column_ = ColumnsOf(prior);
  num_prior_columns_ = static_cast<int>(prior_column_.size());
  prior_x_.resize(prior.num_cells());
  prior_y_.resize(prior.num_cells());
  prior_counts_.assign(prior.num_cells() * num_prior_columns_ * 2, 0.0);
  for (std::size_t i = 0; i < prior.num_cells(); ++i) {
    const Eigen::Vector2d c = prior.grid().CellCenter(prior.cells()[i].cell);
    prior_x_[i] = c.x();
    prior_y_[i] = c.y();
    for (const TxCounters& t : prior.cells()[i].counters) {
      double* counts = &prior_counts_[(i * num_prior_columns_ + prior_column_.at(t.id)) * 2];
      counts[0] = t.seen;
      counts[1] = t.not_seen;
    }
  }
  stamp_.assign(user.num_cells(), 0);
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
  accumulated_.resize(user_.num_cells() * num_pairs * 2);

  const HexGrid& grid = user_.grid();
  const Eigen::Matrix2d& rot = user_from_prior.rotation();
  const double r00 = rot(0, 0), r01 = rot(0, 1), r10 = rot(1, 0), r11 = rot(1, 1);
  const double tx = user_from_prior.translation().x();
  const double ty = user_from_prior.translation().y();
  const std::size_t num_prior = prior_x_.size();
  for (std::size_t i = 0; i < num_prior; ++i) {
    const double x = r00 * prior_x_[i] + r01 * prior_y_[i] + tx;
    const double y = r10 * prior_x_[i] + r11 * prior_y_[i] + ty;
    const std::int64_t row = user_.IndexOf(CellKey(grid.PointToCell(x, y)));
    if (row < 0) continue;
    double* acc = &accumulated_[static_cast<std::size_t>(row) * num_pairs * 2];
    if (stamp_[row] != epoch_) {
      stamp_[row] = epoch_;
      touched_.push_back(static_cast<std::uint32_t>(row));
      std::fill(acc, acc + num_pairs * 2, 0.0);
    }
    const double* counts = &prior_counts_[i * num_prior_columns_ * 2];
    for (std::size_t k = 0; k < num_pairs; ++k) {
      acc[2 * k] += counts[2 * prior_cols[k]];
      acc[2 * k + 1] += counts[2 * prior_cols[k] + 1];
    }
  }

  for (const std::uint32_t row : touched_) {
    const double* acc = &accumulated_[static_cast<std::size_t>(row) * num_pairs * 2];
    const double* user_h = &user_h_[static_cast<std::size_t>(row) * num_user_columns_];
    bool compared = false;
    bool marked = false;
    for (std::size_t k = 0; k < num_pairs; ++k) {
      const double hu = user_h[user_cols[k]];
      const double seen = acc[2 * k];
      const double not_seen = acc[2 * k + 1];
      if (std::isnan(hu) || seen + not_seen <= 0.0) continue;
      compared = true;
      if (!(std::abs(hu - HexRatio(seen, not_seen)) < h_threshold_)) {  // eq. 3.14
        marked = true;
        break;
      }
    }
    if (compared) {
      ++result.n_common;
      if (marked) ++result.n_marked;
    }
  }
  return result;
}

}  // namespace fleetmap

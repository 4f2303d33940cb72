#include "core/matching/matching_options.h"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace fleetmap {
namespace {

template <typename T>
std::string Violation(std::string_view field, T value, std::string_view rule) {
  std::ostringstream out;
  out << "MatchingOptions." << field << ": value " << value << " " << rule;
  return out.str();
}

}  // namespace

std::string_view MatchingMethodName(MatchingMethod method) {
  switch (method) {
    case MatchingMethod::kStandard:
      return "standard";
    case MatchingMethod::kRotation:
      return "rotation";
  }
  return "unknown";
}

int MatchingOptions::MinCommonCells(std::size_t user_cells, std::size_t prior_cells) const {
  const double smaller = static_cast<double>(std::min(user_cells, prior_cells));
  // The product is rounded up, less a tolerance for its rounding: 0.1 * 30
  // needs 3 hexagons, not 4.
  const int grown = static_cast<int>(std::ceil(min_common_fraction * smaller - 1e-9));
  return std::max(min_common_cells, grown);
}

Status MatchingOptions::Validate() const {
  const auto positive = [](double v) { return std::isfinite(v) && v > 0.0; };
  if (nt < 2 || nt > 6) return Error(Violation("nt", nt, "is outside [2, 6]"));
  if (!positive(reliable_max_std_m)) {
    return Error(Violation("reliable_max_std_m", reliable_max_std_m, "must be finite and > 0"));
  }
  if (!positive(association_distance_m)) {
    return Error(
        Violation("association_distance_m", association_distance_m, "must be finite and > 0"));
  }
  if (!positive(rotation_step_deg) || rotation_step_deg > 180.0) {
    return Error(Violation("rotation_step_deg", rotation_step_deg, "is outside (0, 180]"));
  }
  if (max_list_size < 1) return Error(Violation("max_list_size", max_list_size, "must be >= 1"));
  if (!positive(h_threshold) || h_threshold > 1.0) {
    return Error(Violation("h_threshold", h_threshold, "is outside (0, 1]"));
  }
  if (!std::isfinite(v_threshold) || v_threshold < 0.0 || v_threshold > 1.0) {
    return Error(Violation("v_threshold", v_threshold, "is outside [0, 1]"));
  }
  if (min_informative_cells < 0) {
    return Error(Violation("min_informative_cells", min_informative_cells, "must be >= 0"));
  }
  if (min_observed_common_cells < 0) {
    return Error(Violation("min_observed_common_cells", min_observed_common_cells, "must be >= 0"));
  }
  if (min_common_cells < 1) {
    return Error(Violation("min_common_cells", min_common_cells, "must be >= 1"));
  }
  if (!std::isfinite(min_common_fraction) || min_common_fraction < 0.0 ||
      min_common_fraction > 1.0) {
    return Error(Violation("min_common_fraction", min_common_fraction, "is outside [0, 1]"));
  }
  if (!std::isfinite(outsupported_distance_m) || outsupported_distance_m < 0.0) {
    return Error(
        Violation("outsupported_distance_m", outsupported_distance_m, "must be finite and >= 0"));
  }
  if (!std::isfinite(bayes_factor) || bayes_factor <= 1.0) {
    return Error(Violation("bayes_factor", bayes_factor, "must be finite and > 1"));
  }
  if (!std::isfinite(separation_marked_weight) || separation_marked_weight < 0.0) {
    return Error(
        Violation("separation_marked_weight", separation_marked_weight, "must be finite and >= 0"));
  }
  if (!std::isfinite(separation_min_score)) {
    return Error(Violation("separation_min_score", separation_min_score, "must be finite"));
  }
  if (separation_association_slack < 0 || separation_association_slack > 1000) {
    return Error(Violation("separation_association_slack", separation_association_slack,
                           "is outside [0, 1000]"));
  }
  if (!std::isfinite(separation_margin) || separation_margin < 0.0) {
    return Error(Violation("separation_margin", separation_margin, "must be finite and >= 0"));
  }
  if (!positive(separation_distance_m)) {
    return Error(
        Violation("separation_distance_m", separation_distance_m, "must be finite and > 0"));
  }
  if (!std::isfinite(association_margin) ||
      (association_margin != 0.0 && association_margin < 1.0)) {
    return Error(Violation("association_margin", association_margin, "must be 0 (off) or >= 1"));
  }
  if (!std::isfinite(duplicate_distance_m) || duplicate_distance_m < 0.0) {
    return Error(
        Violation("duplicate_distance_m", duplicate_distance_m, "must be finite and >= 0"));
  }
  if (!std::isfinite(ray_reach_m) || ray_reach_m < 0.0 || ray_reach_m > 100.0) {
    return Error(Violation("ray_reach_m", ray_reach_m, "is outside [0, 100]"));
  }
  if (ray_seen_only && ray_not_seen_only) {
    return Error(Violation("ray_not_seen_only", "true",
                           "cannot be set with ray_seen_only (each keeps one half of the rays)"));
  }
  if (mismatch_tolerance_rings < 0 || mismatch_tolerance_rings > 3) {
    return Error(
        Violation("mismatch_tolerance_rings", mismatch_tolerance_rings, "is outside [0, 3]"));
  }
  if (candidate_pool_size < max_list_size) {
    return Error(Violation("candidate_pool_size", candidate_pool_size,
                           "must be >= max_list_size (" + std::to_string(max_list_size) + ")"));
  }
  if (!positive(particle_grid_m)) {
    return Error(Violation("particle_grid_m", particle_grid_m, "must be finite and > 0"));
  }
  return {};
}

}  // namespace fleetmap

#include "core/io/options_file.h"

#include "core/io/text_proto.h"

namespace fleetmap {

MatchingOptions ApplyProto(const proto::MatchingOptions& m, MatchingOptions o) {
  if (m.method() == proto::MATCHING_METHOD_STANDARD) o.method = MatchingMethod::kStandard;
  if (m.method() == proto::MATCHING_METHOD_ROTATION) o.method = MatchingMethod::kRotation;
  if (m.has_nt()) o.nt = m.nt();
  if (m.has_reliable_max_std_m()) o.reliable_max_std_m = m.reliable_max_std_m();
  if (m.has_association_distance_m()) o.association_distance_m = m.association_distance_m();
  if (m.has_rotation_step_deg()) o.rotation_step_deg = m.rotation_step_deg();
  if (m.has_max_list_size()) o.max_list_size = m.max_list_size();
  if (m.has_h_threshold()) o.h_threshold = m.h_threshold();
  if (m.has_v_threshold()) o.v_threshold = m.v_threshold();
  if (m.has_check_stage()) o.check_stage = m.check_stage();
  if (m.has_min_common_cells()) o.min_common_cells = m.min_common_cells();
  if (m.has_min_informative_cells()) o.min_informative_cells = m.min_informative_cells();
  if (m.has_min_common_fraction()) o.min_common_fraction = m.min_common_fraction();
  if (m.has_mismatch_test() && m.mismatch_test() == proto::MISMATCH_TEST_BAYES_FACTOR) {
    o.mismatch_test = MatchingOptions::MismatchTest::kBayesFactor;
  }
  if (m.has_mismatch_test() && m.mismatch_test() == proto::MISMATCH_TEST_H_THRESHOLD) {
    o.mismatch_test = MatchingOptions::MismatchTest::kHThreshold;
  }
  if (m.has_bayes_factor()) o.bayes_factor = m.bayes_factor();
  if (m.has_outsupported_distance_m()) o.outsupported_distance_m = m.outsupported_distance_m();
  if (m.has_mismatch_tolerance_rings()) o.mismatch_tolerance_rings = m.mismatch_tolerance_rings();
  if (m.has_area_weighted_move()) o.area_weighted_move = m.area_weighted_move();
  if (m.has_association_margin()) o.association_margin = m.association_margin();
  if (m.has_duplicate_distance_m()) o.duplicate_distance_m = m.duplicate_distance_m();
  if (m.has_ray_reach_m()) o.ray_reach_m = m.ray_reach_m();
  if (m.has_ray_seen_only()) o.ray_seen_only = m.ray_seen_only();
  if (m.has_ray_once_per_visit()) o.ray_once_per_visit = m.ray_once_per_visit();
  if (m.has_ray_not_seen_only()) o.ray_not_seen_only = m.ray_not_seen_only();
  if (m.has_min_observed_common_cells()) {
    o.min_observed_common_cells = m.min_observed_common_cells();
  }
  if (m.has_informative_by_base_rate()) o.informative_by_base_rate = m.informative_by_base_rate();
  if (m.has_separation_among_passing()) o.separation_among_passing = m.separation_among_passing();
  if (m.has_separation_association_slack()) {
    o.separation_association_slack = m.separation_association_slack();
  }
  if (m.has_accept_first_without_overlap()) {
    o.accept_first_without_overlap = m.accept_first_without_overlap();
  }
  if (m.has_candidate_pool_size()) o.candidate_pool_size = m.candidate_pool_size();
  if (m.has_particle_grid_m()) o.particle_grid_m = m.particle_grid_m();
  if (m.has_selection()) {
    switch (m.selection()) {
      case proto::CANDIDATE_SELECTION_FIRST_PASSING:
        o.selection = MatchingOptions::Selection::kFirstPassing;
        break;
      case proto::CANDIDATE_SELECTION_BEST_VISIBILITY:
        o.selection = MatchingOptions::Selection::kBestVisibility;
        break;
      case proto::CANDIDATE_SELECTION_SEPARATED:
        o.selection = MatchingOptions::Selection::kSeparated;
        break;
      default:  // UNSPECIFIED keeps the default; CheckEnums refuses unnamed values
        break;
    }
  }
  if (m.has_separation_marked_weight()) o.separation_marked_weight = m.separation_marked_weight();
  if (m.has_separation_min_score()) o.separation_min_score = m.separation_min_score();
  if (m.has_separation_margin()) o.separation_margin = m.separation_margin();
  if (m.has_separation_distance_m()) o.separation_distance_m = m.separation_distance_m();
  return o;
}

proto::MatchingOptions ToProto(const MatchingOptions& o) {
  proto::MatchingOptions m;
  m.set_method(o.method == MatchingMethod::kStandard ? proto::MATCHING_METHOD_STANDARD
                                                     : proto::MATCHING_METHOD_ROTATION);
  m.set_nt(o.nt);
  m.set_reliable_max_std_m(o.reliable_max_std_m);
  m.set_association_distance_m(o.association_distance_m);
  m.set_rotation_step_deg(o.rotation_step_deg);
  m.set_max_list_size(o.max_list_size);
  m.set_h_threshold(o.h_threshold);
  m.set_v_threshold(o.v_threshold);
  m.set_check_stage(o.check_stage);
  m.set_min_common_cells(o.min_common_cells);
  m.set_min_informative_cells(o.min_informative_cells);
  m.set_min_common_fraction(o.min_common_fraction);
  m.set_mismatch_test(o.mismatch_test == MatchingOptions::MismatchTest::kBayesFactor
                          ? proto::MISMATCH_TEST_BAYES_FACTOR
                          : proto::MISMATCH_TEST_H_THRESHOLD);
  m.set_bayes_factor(o.bayes_factor);
  m.set_outsupported_distance_m(o.outsupported_distance_m);
  m.set_mismatch_tolerance_rings(o.mismatch_tolerance_rings);
  m.set_area_weighted_move(o.area_weighted_move);
  m.set_association_margin(o.association_margin);
  m.set_duplicate_distance_m(o.duplicate_distance_m);
  m.set_ray_reach_m(o.ray_reach_m);
  m.set_ray_seen_only(o.ray_seen_only);
  m.set_ray_once_per_visit(o.ray_once_per_visit);
  m.set_ray_not_seen_only(o.ray_not_seen_only);
  m.set_min_observed_common_cells(o.min_observed_common_cells);
  m.set_informative_by_base_rate(o.informative_by_base_rate);
  m.set_separation_among_passing(o.separation_among_passing);
  m.set_separation_association_slack(o.separation_association_slack);
  m.set_accept_first_without_overlap(o.accept_first_without_overlap);
  m.set_candidate_pool_size(o.candidate_pool_size);
  m.set_particle_grid_m(o.particle_grid_m);
  switch (o.selection) {
    case MatchingOptions::Selection::kFirstPassing:
      m.set_selection(proto::CANDIDATE_SELECTION_FIRST_PASSING);
      break;
    case MatchingOptions::Selection::kBestVisibility:
      m.set_selection(proto::CANDIDATE_SELECTION_BEST_VISIBILITY);
      break;
    case MatchingOptions::Selection::kSeparated:
      m.set_selection(proto::CANDIDATE_SELECTION_SEPARATED);
      break;
  }
  m.set_separation_marked_weight(o.separation_marked_weight);
  m.set_separation_min_score(o.separation_min_score);
  m.set_separation_margin(o.separation_margin);
  m.set_separation_distance_m(o.separation_distance_m);
  return m;
}

Status CheckEnums(const proto::MatchingOptions& message) {
  if (!proto::MatchingMethod_IsValid(message.method())) {
    return Error("method: value " + std::to_string(message.method()) + " is not a MatchingMethod");
  }
  if (message.has_selection() && !proto::CandidateSelection_IsValid(message.selection())) {
    return Error("selection: value " + std::to_string(message.selection()) +
                 " is not a CandidateSelection");
  }
  if (message.has_mismatch_test() && !proto::MismatchTest_IsValid(message.mismatch_test())) {
    return Error("mismatch_test: value " + std::to_string(message.mismatch_test()) +
                 " is not a MismatchTest");
  }
  return {};
}

Result<MatchingOptions> ReadMatchingOptionsFile(const std::filesystem::path& path) {
  proto::MatchingOptions message;
  if (Status s = ReadTextProtoFile(path, message); !s) return Error(s.error());
  if (Status s = CheckEnums(message); !s) return Error(path.string() + ": " + s.error());
  MatchingOptions options = ApplyProto(message, MatchingOptions{});
  if (Status s = options.Validate(); !s) return Error(path.string() + ": " + s.error());
  return options;
}

}  // namespace fleetmap

#include "core/matching/matching_options.h"

#include <cmath>
#include <functional>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace fleetmap {
namespace {

using ::testing::HasSubstr;

TEST(MatchingOptionsTest, DefaultsAreValid) { EXPECT_TRUE(MatchingOptions{}.Validate()); }

struct Rule {
  std::string field;
  std::function<void(MatchingOptions&)> breaks;
};
void PrintTo(const Rule& rule, std::ostream* os) { *os << rule.field; }

class MatchingOptionsRuleTest : public ::testing::TestWithParam<Rule> {};

TEST_P(MatchingOptionsRuleTest, ViolationNamesTheField) {
  MatchingOptions options;
  GetParam().breaks(options);
  const Status status = options.Validate();
  ASSERT_FALSE(status);
  EXPECT_THAT(status.error(), HasSubstr("MatchingOptions." + GetParam().field + ": value"));
}

INSTANTIATE_TEST_SUITE_P(
    EveryRule, MatchingOptionsRuleTest,
    ::testing::Values(
        Rule{"nt", [](MatchingOptions& o) { o.nt = 1; }},
        Rule{"nt", [](MatchingOptions& o) { o.nt = 7; }},
        Rule{"reliable_max_std_m", [](MatchingOptions& o) { o.reliable_max_std_m = 0; }},
        Rule{"reliable_max_std_m", [](MatchingOptions& o) { o.reliable_max_std_m = NAN; }},
        Rule{"association_distance_m", [](MatchingOptions& o) { o.association_distance_m = -1; }},
        Rule{"association_distance_m",
             [](MatchingOptions& o) { o.association_distance_m = INFINITY; }},
        Rule{"rotation_step_deg", [](MatchingOptions& o) { o.rotation_step_deg = 0; }},
        Rule{"rotation_step_deg", [](MatchingOptions& o) { o.rotation_step_deg = 200; }},
        Rule{"max_list_size", [](MatchingOptions& o) { o.max_list_size = 0; }},
        Rule{"h_threshold", [](MatchingOptions& o) { o.h_threshold = 0; }},
        Rule{"h_threshold", [](MatchingOptions& o) { o.h_threshold = 1.5; }},
        Rule{"v_threshold", [](MatchingOptions& o) { o.v_threshold = -0.1; }},
        Rule{"v_threshold", [](MatchingOptions& o) { o.v_threshold = 1.1; }},
        Rule{"min_common_cells", [](MatchingOptions& o) { o.min_common_cells = 0; }},
        Rule{"min_common_fraction", [](MatchingOptions& o) { o.min_common_fraction = -0.1; }},
        Rule{"min_common_fraction", [](MatchingOptions& o) { o.min_common_fraction = 1.5; }},
        Rule{"min_common_fraction", [](MatchingOptions& o) { o.min_common_fraction = NAN; }},
        Rule{"bayes_factor", [](MatchingOptions& o) { o.bayes_factor = 1.0; }},
        Rule{"outsupported_distance_m",
             [](MatchingOptions& o) { o.outsupported_distance_m = -1.0; }},
        Rule{"bayes_factor", [](MatchingOptions& o) { o.bayes_factor = INFINITY; }},
        Rule{"mismatch_tolerance_rings",
             [](MatchingOptions& o) { o.mismatch_tolerance_rings = -1; }},
        Rule{"mismatch_tolerance_rings",
             [](MatchingOptions& o) { o.mismatch_tolerance_rings = 4; }},
        Rule{"association_margin", [](MatchingOptions& o) { o.association_margin = 0.5; }},
        Rule{"association_margin", [](MatchingOptions& o) { o.association_margin = NAN; }},
        Rule{"duplicate_distance_m", [](MatchingOptions& o) { o.duplicate_distance_m = -1.0; }},
        Rule{"duplicate_distance_m", [](MatchingOptions& o) { o.duplicate_distance_m = INFINITY; }},
        Rule{"separation_marked_weight",
             [](MatchingOptions& o) { o.separation_marked_weight = -1.0; }},
        Rule{"separation_min_score", [](MatchingOptions& o) { o.separation_min_score = NAN; }},
        Rule{"separation_margin", [](MatchingOptions& o) { o.separation_margin = -0.5; }},
        Rule{"separation_distance_m", [](MatchingOptions& o) { o.separation_distance_m = 0.0; }},
        Rule{"separation_association_slack",
             [](MatchingOptions& o) { o.separation_association_slack = -1; }},
        Rule{"min_observed_common_cells",
             [](MatchingOptions& o) { o.min_observed_common_cells = -1; }},
        Rule{"ray_not_seen_only",
             [](MatchingOptions& o) { o.ray_seen_only = o.ray_not_seen_only = true; }},
        Rule{"candidate_pool_size", [](MatchingOptions& o) { o.candidate_pool_size = 10; }},
        Rule{"particle_grid_m", [](MatchingOptions& o) { o.particle_grid_m = 0; }}),
    [](const auto& param_info) {
      return param_info.param.field + "_" + std::to_string(param_info.index);
    });

}  // namespace
}  // namespace fleetmap

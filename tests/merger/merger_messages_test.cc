#include "merger/merger_messages.h"

#include <gtest/gtest.h>

namespace fleetmap {
namespace {

// A report survives the trip to its DDS sample and back, field for field.
TEST(MergerMessagesTest, AReportRoundTripsThroughItsSample) {
  AlignmentReport r;
  r.agent_id = "agent02";
  r.revision = 1798150864566022u;
  r.verdict = AgentVerdict::kMerged;
  r.reason = "matched against agent01";
  r.merged_revision = 1798150864566021u;
  r.global_from_agent = Rigid2d(-0.89, Eigen::Vector2d(1.5, -2.25));
  r.reference_agent_id = "agent01";
  r.associations = {{3, 7}, {4, 9}};
  r.v_ratio = 0.125;
  r.n_common = 14;
  r.candidates_tried = 23;
  for (const bool flag : {false, true}) {
    r.provisional = flag;
    r.agent_finished = !flag;
    const IdlAlignmentReport sample(r);
    const AlignmentReport back = ReportFromIdl(sample.sample());
    EXPECT_EQ(back, r) << "provisional " << flag;
    EXPECT_EQ(back.agent_finished, !flag);
  }
}

}  // namespace
}  // namespace fleetmap

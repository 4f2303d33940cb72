#include "core/occupancy/sparse_occupancy.h"

#include <cmath>

#include <gtest/gtest.h>

#include "merger/occupancy_fusion.h"

namespace fleetmap::occupancy {
namespace {

SparseOccupancyMap Map(const std::string& agent, std::uint64_t revision, float prior,
                       std::vector<std::pair<VoxelKey, float>> voxels) {
  SparseOccupancyMap m;
  m.agent_id = agent;
  m.frame_id = EnuFrameId(48.0, 11.0, 500.0);
  m.revision = revision;
  m.resolution_m = 5.0;
  m.prior_log_odds = prior;
  for (const auto& [k, l] : voxels) {
    m.keys.push_back(k);
    m.log_odds.push_back(l);
  }
  return m;
}

TEST(SparseOccupancyTest, FusionSumsEvidenceAndCountsThePriorOnce) {
  const SparseOccupancyMap a = Map("a", 1, -1.0f, {{{0, 0, 0}, 1.0f}, {{1, 0, 0}, -3.0f}});
  const SparseOccupancyMap b = Map("b", 1, -1.0f, {{{0, 0, 0}, 0.5f}, {{0, 2, 1}, 2.0f}});
  const auto ab = FuseOccupancy(std::vector{a, b}, "merger");
  ASSERT_TRUE(ab) << ab.error();
  ASSERT_EQ(ab->keys.size(), 3u);
  EXPECT_EQ(ab->agent_id, "merger");
  EXPECT_EQ(ab->prior_log_odds, -1.0f);
  EXPECT_FLOAT_EQ(ab->log_odds[0], -1.0f + 2.0f + 1.5f);  // (0,0,0): both
  EXPECT_FLOAT_EQ(ab->log_odds[1], 2.0f);                 // (0,2,1): b only
  EXPECT_FLOAT_EQ(ab->log_odds[2], -3.0f);                // (1,0,0): a only
  // Order does not matter.
  const auto ba = FuseOccupancy(std::vector{b, a}, "merger");
  ASSERT_TRUE(ba);
  EXPECT_EQ(ba->keys, ab->keys);
  EXPECT_EQ(ba->log_odds, ab->log_odds);
  EXPECT_TRUE(ab->Validate());
}

TEST(SparseOccupancyTest, MapsOfAnotherFrameOrResolutionDoNotFuse) {
  const SparseOccupancyMap a = Map("a", 1, 0.0f, {{{0, 0, 0}, 1.0f}});
  SparseOccupancyMap b = Map("b", 1, 0.0f, {{{0, 0, 0}, 1.0f}});
  b.frame_id = EnuFrameId(48.0, 11.1, 500.0);
  const auto frame = FuseOccupancy(std::vector{a, b}, "m");
  ASSERT_FALSE(frame);
  EXPECT_NE(frame.error().find("occupancy map of b"), std::string::npos) << frame.error();
  b = Map("b", 1, 0.0f, {});
  b.resolution_m = 2.5;
  EXPECT_FALSE(FuseOccupancy(std::vector{a, b}, "m"));
}

TEST(SparseOccupancyTest, ValidationNamesTheField) {
  const auto error = [](SparseOccupancyMap m) {
    const Status s = m.Validate();
    return s ? std::string() : s.error();
  };
  SparseOccupancyMap m = Map("a", 3, 0.0f, {{{0, 0, 0}, 1.0f}, {{0, 0, 1}, 1.0f}});
  EXPECT_EQ(error(m), "");
  SparseOccupancyMap bad = m;
  bad.resolution_m = 0.0;
  EXPECT_NE(error(bad).find("resolution_m"), std::string::npos);
  bad = m;
  bad.frame_id.clear();
  EXPECT_NE(error(bad).find("frame_id"), std::string::npos);
  bad = m;
  bad.log_odds[1] = NAN;
  EXPECT_NE(error(bad).find("log_odds[1]"), std::string::npos);
  bad = m;
  bad.keys[1] = bad.keys[0];
  EXPECT_NE(error(bad).find("repeated or out of order"), std::string::npos);
  bad = m;
  bad.log_odds.pop_back();
  EXPECT_NE(error(bad).find("lengths 2 and 1"), std::string::npos);
  EXPECT_NE(error(bad).find("occupancy map of a revision 3"), std::string::npos);
}

TEST(SparseOccupancyTest, LatticeGridsOfTwoAgentsShareVoxels) {
  const VoxelGrid g1 = LatticeGrid({-12.0, 3.0, 0.0}, {40.0, 20.0, 30.0}, 5.0);
  const VoxelGrid g2 = LatticeGrid({7.0, -30.0, 0.0}, {60.0, 25.0, 30.0}, 5.0);
  LogOddsMap m1(g1, {0.2, 8.0}), m2(g2, {0.2, 8.0});
  // The same reading from the same place, its whole ray inside both grids
  // (whose origins differ): the same voxels, the same keys.
  m1.AddReading({20.0, 5.0, 1.5}, 60.0, 45.0, 0.1, 1.0);
  m2.AddReading({20.0, 5.0, 1.5}, 60.0, 45.0, 0.1, 1.0);
  const SparseOccupancyMap s1 = ToSparse(m1, g1, 0.2), s2 = ToSparse(m2, g2, 0.2);
  ASSERT_FALSE(s1.keys.empty());
  EXPECT_EQ(s1.keys, s2.keys);
  EXPECT_EQ(s1.log_odds, s2.log_odds);
  EXPECT_EQ(s1.keys.front(), (VoxelKey{4, 1, 0}));  // the receiver's voxel: (20, 5, 1.5) / 5
  EXPECT_FLOAT_EQ(s1.prior_log_odds, static_cast<float>(std::log(0.25)));
}

TEST(OccupancyFusionTest, KeepsEachAgentsLatestAndRefusesWhatDoesNotFit) {
  OccupancyFusion fusion("merger");
  ASSERT_TRUE(*fusion.Submit(Map("a", 2, 0.0f, {{{0, 0, 0}, 1.0f}})));
  EXPECT_FALSE(*fusion.Submit(Map("a", 1, 0.0f, {{{0, 0, 0}, 5.0f}})));  // older
  EXPECT_FALSE(*fusion.Submit(Map("a", 2, 0.0f, {{{0, 0, 0}, 5.0f}})));  // duplicate
  ASSERT_TRUE(*fusion.Submit(Map("b", 1, 0.0f, {{{0, 0, 0}, 2.0f}})));
  EXPECT_FLOAT_EQ(fusion.fused().log_odds[0], 3.0f);
  EXPECT_EQ(fusion.fused().revision, 2u);
  SparseOccupancyMap other = Map("c", 1, 0.0f, {{{0, 0, 0}, 2.0f}});
  other.resolution_m = 1.0;
  EXPECT_FALSE(fusion.Submit(other));
  SparseOccupancyMap broken = Map("a", 3, 0.0f, {{{0, 0, 0}, NAN}});
  EXPECT_FALSE(fusion.Submit(broken));
  EXPECT_FLOAT_EQ(fusion.fused().log_odds[0], 3.0f);  // unchanged
  EXPECT_EQ(fusion.agents().size(), 2u);
  EXPECT_EQ(fusion.agents()[0].revision, 2u);
}

TEST(OccupancyFusionTest, ItsStateRestoresTheSameFusionAndBadStatesAreRefused) {
  OccupancyFusion fusion("merger");
  for (const SparseOccupancyMap& m :
       {Map("a", 2, -1.0f, {{{-3, 4, 1}, -2.5f}, {{0, 0, 0}, 1.0f}}),
        Map("b", 5, -1.0f, {{{0, 0, 0}, 2.0f}}), Map("a", 3, -1.0f, {{{0, 0, 0}, 1.5f}})}) {
    const Result<bool> changed = fusion.Submit(m);
    ASSERT_TRUE(changed && *changed) << (changed ? "unchanged" : changed.error());
  }
  proto::MergerState state;
  fusion.AddToState(state);
  ASSERT_EQ(state.occupancy_agents_size(), 2);
  EXPECT_EQ(state.occupancy_revision(), 3u);
  const auto restored = OccupancyFusion::FromState(state, "merger");
  ASSERT_TRUE(restored) << restored.error();
  EXPECT_EQ(restored->fused().revision, 3u);
  EXPECT_EQ(restored->fused().keys, fusion.fused().keys);
  EXPECT_EQ(restored->fused().log_odds, fusion.fused().log_odds);
  ASSERT_EQ(restored->agents().size(), 2u);
  EXPECT_EQ(restored->agents()[0].revision, 3u);
  EXPECT_EQ(restored->agents()[1].keys, fusion.agents()[1].keys);
  EXPECT_TRUE(OccupancyFusion::FromState(proto::MergerState{}, "m"));  // nothing yet

  const auto error = [](const proto::MergerState& s) {
    const auto r = OccupancyFusion::FromState(s, "merger");
    return r ? std::string() : r.error();
  };
  proto::MergerState bad = state;
  bad.mutable_occupancy_agents(1)->add_keys(7);
  EXPECT_NE(error(bad).find("occupancy_agents[1] (agent b): keys holds 4 values"),
            std::string::npos)
      << error(bad);
  bad = state;
  bad.mutable_occupancy_agents(0)->set_log_odds(0, NAN);
  EXPECT_NE(error(bad).find("occupancy_agents[0] (agent a)"), std::string::npos) << error(bad);
  EXPECT_NE(error(bad).find("log_odds[0]"), std::string::npos) << error(bad);
  bad = state;
  *bad.add_occupancy_agents() = state.occupancy_agents(0);
  EXPECT_NE(error(bad).find("there twice"), std::string::npos) << error(bad);
  bad = state;
  bad.mutable_occupancy_agents(1)->set_resolution_m(2.0);
  EXPECT_NE(error(bad).find("agent b"), std::string::npos) << error(bad);
  bad = state;
  bad.set_occupancy_revision(1);
  EXPECT_NE(error(bad).find("occupancy_revision 1"), std::string::npos) << error(bad);
}

}  // namespace
}  // namespace fleetmap::occupancy

#include "merger/pending_maps.h"

#include <thread>

#include <gtest/gtest.h>

namespace fleetmap {
namespace {

// A map as the decoding thread hands it over, with its prior table.
PreparedAgentMap Map(const std::string& agent, std::uint64_t revision) {
  HybridMap map;
  map.agent_id = agent;
  map.revision = revision;
  map.visibility = VisibilityMap(1.0);
  map.visibility.Add({0, 0}, 1, static_cast<double>(revision), 0.0);
  return PrepareAgentMap(std::move(map), MatchingOptions{});
}

TEST(PendingMapsTest, KeepsEachAgentsHighestRevisionAndEveryRefusal) {
  PendingMaps pending;
  EXPECT_TRUE(pending.empty());
  pending.Put(Map("b", 3));
  pending.Put(Map("a", 1));
  pending.Put(Map("b", 5));  // overtakes 3
  pending.Put(Map("b", 4));  // older than the pending 5: dropped
  pending.Put(Map("b", 5));  // a duplicate: dropped
  pending.Refuse({"c", 7, "visibility.cells[0].seen[0]: value nan is not finite"});
  pending.Refuse({"a", 2, "max_cells"});
  EXPECT_FALSE(pending.empty());

  PendingMaps::Batch batch = pending.Take();
  ASSERT_EQ(batch.maps.size(), 2u);
  EXPECT_EQ(batch.maps[0].map.agent_id, "a");
  EXPECT_EQ(batch.maps[0].map.revision, 1u);
  EXPECT_EQ(batch.maps[1].map.agent_id, "b");
  EXPECT_EQ(batch.maps[1].map.revision, 5u);
  EXPECT_EQ(batch.maps[1].map.visibility.Counter({0, 0}, 1)->seen, 5.0);  // the map itself kept
  ASSERT_NE(batch.maps[1].prior_table, nullptr);                          // and its table with it
  EXPECT_EQ(batch.maps[1].prior_table->num_cells, 1u);
  EXPECT_EQ(batch.overtaken, 3u);
  ASSERT_EQ(batch.refused.size(), 2u);
  EXPECT_EQ(batch.refused[0].agent_id, "c");
  EXPECT_EQ(batch.refused[1].revision, 2u);

  // Taken means gone; a lower revision is pending again once the higher one
  // was taken (FleetMerger::Submit, which knows the merged revision, drops it).
  EXPECT_TRUE(pending.empty());
  EXPECT_TRUE(pending.Take().maps.empty());
  pending.Put(Map("b", 2));
  batch = pending.Take();
  ASSERT_EQ(batch.maps.size(), 1u);
  EXPECT_EQ(batch.maps[0].map.revision, 2u);
  EXPECT_EQ(batch.overtaken, 0u);
}

TEST(PendingMapsTest, WaitUntilEmptyReturnsOnceTheLoopTookEverything) {
  PendingMaps pending;
  EXPECT_TRUE(pending.WaitUntilEmpty(std::chrono::milliseconds(0)));
  pending.Refuse({"a", 1, "why"});
  EXPECT_FALSE(pending.WaitUntilEmpty(std::chrono::milliseconds(1)));  // a refusal is pending too
  pending.Put(Map("a", 2));
  std::thread loop([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    (void)pending.Take();
  });
  EXPECT_TRUE(pending.WaitUntilEmpty(std::chrono::seconds(30)));
  loop.join();
}

TEST(PendingMapsTest, APutFromAnotherThreadIsTakenWhole) {
  PendingMaps pending;
  constexpr int kRevisions = 2000;
  std::thread producer([&] {
    for (int r = 1; r <= kRevisions; ++r) pending.Put(Map(r % 2 ? "odd" : "even", r));
  });
  std::uint64_t last_odd = 0, last_even = 0;
  while (last_odd < kRevisions - 1 || last_even < kRevisions) {
    for (const PreparedAgentMap& prepared : pending.Take().maps) {
      const HybridMap& map = prepared.map;
      std::uint64_t& last = map.agent_id == "odd" ? last_odd : last_even;
      EXPECT_GT(map.revision, last);  // each agent's revisions only grow
      EXPECT_EQ(map.visibility.Counter({0, 0}, 1)->seen, static_cast<double>(map.revision));
      last = map.revision;
    }
  }
  producer.join();
  EXPECT_TRUE(pending.empty());
}

}  // namespace
}  // namespace fleetmap

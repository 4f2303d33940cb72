#include "tools/fleet_observer.h"

#include <unistd.h>

#include <chrono>
#include <thread>

#include <gtest/gtest.h>

namespace fleetmap::tools {
namespace {

AlignmentReport Report(const std::string& id, std::uint64_t revision, AgentVerdict verdict) {
  AlignmentReport r;
  r.agent_id = id;
  r.revision = revision;
  r.verdict = verdict;
  r.merged_revision =
      verdict == AgentVerdict::kMerged || verdict == AgentVerdict::kAnchor ? revision : 0;
  return r;
}

// Settled() in a fleet of Channel-SLAM agents: the merged map and the reports.
TEST(FleetObserverTest, AHybridFleetSettlesWhenTheMergedMapHoldsWhatTheReportsMerge) {
  FleetObserver o;
  EXPECT_FALSE(o.Settled());  // nothing heard
  o.agents["a1"] = {1.0, true, 4};
  o.agents["a2"] = {1.0, true, 3};
  o.reports["a1"] = Report("a1", 4, AgentVerdict::kAnchor);
  o.merged = MergedMapMessage{"m", "a1", {{"a1", 4}}, false, {}};
  EXPECT_FALSE(o.Settled());  // a2 heard of, neither reported on nor in an occupancy
  o.reports["a2"] = Report("a2", 3, AgentVerdict::kRejected);
  EXPECT_TRUE(o.Settled());  // a2 left out, as its report says
  o.reports["a2"] = Report("a2", 3, AgentVerdict::kMerged);
  EXPECT_FALSE(o.Settled());  // merged by its report, not yet in the merged map
  o.merged->agents.push_back({"a2", 3});
  EXPECT_TRUE(o.Settled());
  o.merged->provisional = true;
  EXPECT_FALSE(o.Settled());
}

// A fleet of GNSS agents (no merged map, no report), and one mixing both kinds.
TEST(FleetObserverTest, GnssAgentsSettleWhenTheMergedOccupancyHoldsTheirLastRevision) {
  FleetObserver o;
  o.agents["walker1"] = {1.0, true, 2};
  EXPECT_FALSE(o.Settled());
  o.occupancy = MergedOccupancyMessage{{{"walker1", 1}}, {}};
  EXPECT_FALSE(o.Settled());  // an older revision
  o.occupancy->agents = {{"walker1", 2}};
  EXPECT_TRUE(o.Settled());

  // A Channel-SLAM agent joins: its report and the merged map count too.
  o.agents["a1"] = {1.0, true, 5};
  EXPECT_FALSE(o.Settled());
  o.reports["a1"] = Report("a1", 5, AgentVerdict::kAnchor);
  EXPECT_FALSE(o.Settled());  // no merged map yet
  o.merged = MergedMapMessage{"m", "a1", {{"a1", 5}}, false, {}};
  EXPECT_TRUE(o.Settled());
  o.agents["walker1"].revision = 3;  // the walker published again
  EXPECT_FALSE(o.Settled());
}

// An agent finished by its status, or by the merger's report relaying it
// (a watcher that joined after the agent exited hears only the report).
TEST(FleetObserverTest, AnAgentFinishedByItsStatusOrByTheReportThatRelaysIt) {
  FleetObserver o;
  EXPECT_FALSE(o.AgentsFinished());  // nobody heard of
  o.reports["a1"] = Report("a1", 4, AgentVerdict::kAnchor);
  EXPECT_EQ(o.AgentIds(), std::vector<std::string>{"a1"});
  EXPECT_FALSE(o.Finished("a1"));
  EXPECT_FALSE(o.AgentsFinished());
  o.reports["a1"].agent_finished = true;
  EXPECT_TRUE(o.Finished("a1"));
  EXPECT_TRUE(o.AgentsFinished());
  o.agents["a2"] = {0.5, false, 2};  // heard by its status only, running
  EXPECT_EQ(o.AgentIds(), (std::vector<std::string>{"a1", "a2"}));
  EXPECT_FALSE(o.AgentsFinished());
  o.agents["a2"].finished = true;
  EXPECT_TRUE(o.AgentsFinished());
  EXPECT_FALSE(o.Finished("nobody"));
}

// A status writer of the fleet's partition: an agent's heartbeat.
struct StatusSender {
  std::unique_ptr<dds::Node> node;
  dds::Writer<fleetmap_dds_AgentStatus> writer;

  void Send(const char* id) const {
    fleetmap_dds_AgentStatus s{};
    s.agent_id = const_cast<char*>(id);
    s.state = fleetmap_dds_kAgentRunning;
    ASSERT_TRUE(writer.Write(s));
  }
};

// Over DDS on loopback (domain 71, a partition of this process): an agent
// that goes a lease (3 s) without a status while the observer does not poll,
// and is heard again before the next poll, shows in `fell_silent` of that
// poll, alive; one that kept sending does not. With the heartbeats alone a
// tool whose loop was busy through the lapse takes the new status before it
// ever expires the old one: the suspected cause of the LAN outage test's
// failure of 2026-12-25 11:17 (watch printed no silent line).
TEST(FleetObserverTest, AnAgentSilentForALeaseBetweenTwoPollsFellSilentThoughHeardAgain) {
  using namespace std::chrono_literals;
  const std::string partition = "fleet-observer-test-" + std::to_string(::getpid());
  auto observer = FleetObserver::Open(71, partition, "fleet_observer_test");
  ASSERT_TRUE(observer) << observer.error();
  FleetObserver& o = **observer;
  auto node = dds::Node::Open(71, partition);
  ASSERT_TRUE(node) << node.error();
  StatusSender sender{std::move(*node), {}};
  ASSERT_TRUE(sender.node->endpoints.Open(sender.writer));
  // Until both agents are heard (discovery on loopback takes a moment).
  const auto deadline = std::chrono::steady_clock::now() + 10s;
  while (!(o.heartbeats.alive("lapsed") && o.heartbeats.alive("steady"))) {
    ASSERT_LT(std::chrono::steady_clock::now(), deadline) << "the statuses never arrived";
    sender.Send("lapsed");
    sender.Send("steady");
    std::this_thread::sleep_for(100ms);
    ASSERT_TRUE(o.Poll());
  }
  EXPECT_TRUE(o.fell_silent.empty());
  // No poll for 4.5 s: "steady" sends every 0.5 s, "lapsed" only at the end.
  for (int i = 0; i < 9; ++i) {
    std::this_thread::sleep_for(500ms);
    sender.Send("steady");
  }
  sender.Send("lapsed");
  std::this_thread::sleep_for(300ms);
  ASSERT_TRUE(o.Poll());
  EXPECT_EQ(o.fell_silent, std::vector<std::string>{"lapsed"});
  EXPECT_TRUE(o.heartbeats.alive("lapsed"));  // heard in this poll: back
  EXPECT_TRUE(o.heartbeats.alive("steady"));
  sender.Send("lapsed");
  sender.Send("steady");
  std::this_thread::sleep_for(100ms);
  ASSERT_TRUE(o.Poll());
  EXPECT_TRUE(o.fell_silent.empty());  // each lapse is told once
}

}  // namespace
}  // namespace fleetmap::tools

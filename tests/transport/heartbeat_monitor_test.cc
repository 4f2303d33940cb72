#include "transport/heartbeat_monitor.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace fleetmap::dds {
namespace {

using std::chrono::milliseconds;
using ::testing::ElementsAre;
using ::testing::IsEmpty;

TEST(HeartbeatMonitorTest, AnAgentIsLostALeaseAfterItsLastHeartbeatAndAliveWhenHeardAgain) {
  HeartbeatMonitor m(milliseconds(3000));
  const HeartbeatMonitor::Clock::time_point t0{};
  EXPECT_TRUE(m.Heard("a1", t0));
  EXPECT_FALSE(m.Heard("a1", t0 + milliseconds(500)));  // already alive
  EXPECT_TRUE(m.Heard("a2", t0 + milliseconds(2000)));
  EXPECT_THAT(m.Expire(t0 + milliseconds(3500)), IsEmpty());  // exactly a lease: not yet
  EXPECT_THAT(m.Expire(t0 + milliseconds(3501)), ElementsAre("a1"));
  EXPECT_FALSE(m.alive("a1"));
  EXPECT_TRUE(m.alive("a2"));
  EXPECT_THAT(m.Expire(t0 + milliseconds(4000)), IsEmpty());  // reported once
  EXPECT_THAT(m.Expire(t0 + milliseconds(6000)), ElementsAre("a2"));
  EXPECT_TRUE(m.Heard("a1", t0 + milliseconds(9000)));  // back
  EXPECT_TRUE(m.alive("a1"));
  EXPECT_THAT(m.Expire(t0 + milliseconds(9000)), IsEmpty());
  EXPECT_FALSE(m.alive("never heard of"));
}

TEST(HeartbeatMonitorTest, AnUnregisteredAgentIsNotReportedLostAgain) {
  HeartbeatMonitor m(milliseconds(3000));
  const HeartbeatMonitor::Clock::time_point t0{};
  EXPECT_FALSE(m.Unregistered("a1"));  // never heard of
  m.Heard("a1", t0);
  EXPECT_TRUE(m.Unregistered("a1"));
  EXPECT_FALSE(m.Unregistered("a1"));
  EXPECT_THAT(m.Expire(t0 + milliseconds(10000)), IsEmpty());
  EXPECT_TRUE(m.Heard("a1", t0 + milliseconds(10000)));
}

}  // namespace
}  // namespace fleetmap::dds

#include "merger/joint_occupancy_worker.h"

#include <atomic>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "tests/testing/gnss_batches.h"

namespace fleetmap {
namespace {

using ::testing::ElementsAre;
using ::testing::HasSubstr;
using ::testing::Pair;

occupancy::JointOccupancyOptions Options() {
  occupancy::JointOccupancyOptions o;
  o.particles_per_fix = 10;  // small: the test is about the thread, not the accuracy
  o.warm_start = false;      // each run a pure function of the batches held
  return o;
}

class JointOccupancyWorkerTest : public ::testing::Test {
 protected:
  void SetUp() override {
    batches_ = testing::CityBlockBatches({"walker1", "walker2"}, 7);
    ASSERT_EQ(batches_.size(), 2u);
  }
  std::vector<occupancy::GnssReadingsBatch> batches_;
};

// Batches queued one after the other, runs on the worker's thread however
// they were coalesced: the last outcome names every agent's latest revision
// and holds the map the mapper makes of those batches offline; a bad batch
// is reported with the mapper's reason and changes nothing.
TEST_F(JointOccupancyWorkerTest, RunsEndWithTheMapOfTheLatestBatchesAndReportRejections) {
  std::atomic<int> woken = 0;
  JointOccupancyWorker worker("merger", Options(), [&] { ++woken; });
  occupancy::GnssReadingsBatch newer = batches_[0];
  newer.revision = 8;
  occupancy::GnssReadingsBatch bad = batches_[1];
  bad.revision = 9;
  bad.readings[0].elevation_deg = 91.0;
  worker.Submit(batches_[0]);
  worker.Submit(batches_[1]);
  worker.Submit(newer);
  worker.Submit(bad);
  worker.WaitIdle();
  std::optional<JointOccupancyWorker::Outcome> outcome = worker.TakeOutcome();
  ASSERT_TRUE(outcome);
  EXPECT_GE(woken.load(), 1);
  ASSERT_EQ(outcome->rejected.size(), 1u);
  EXPECT_THAT(outcome->rejected[0], HasSubstr("readings[0]: elevation 91"));
  ASSERT_TRUE(outcome->run);
  ASSERT_TRUE(*outcome->run) << outcome->run->error();
  EXPECT_THAT(outcome->agents, ElementsAre(Pair("walker1", 8u), Pair("walker2", 7u)));
  EXPECT_GT(outcome->seconds, 0.0);

  occupancy::JointOccupancyMapper offline("merger", Options());
  ASSERT_TRUE(*offline.Submit(newer));
  ASSERT_TRUE(*offline.Submit(batches_[1]));
  const auto expected = offline.Run();
  ASSERT_TRUE(expected) << expected.error();
  const occupancy::SparseOccupancyMap& got = (*outcome->run)->map;
  EXPECT_EQ(got.keys, expected->map.keys);
  EXPECT_EQ(got.log_odds, expected->map.log_odds);
  EXPECT_EQ((*outcome->run)->readings, expected->readings);

  // Taken: nothing more to take. A batch that changes nothing (an older
  // revision) makes no run and no outcome.
  EXPECT_FALSE(worker.TakeOutcome());
  occupancy::GnssReadingsBatch older = batches_[1];
  older.revision = 3;
  worker.Submit(older);
  worker.WaitIdle();
  EXPECT_FALSE(worker.TakeOutcome());
}

// Stopped with a run in progress and batches queued: the destructor lets
// the run finish and returns (sanitizers check the rest).
TEST_F(JointOccupancyWorkerTest, StopsWithARunInProgress) {
  std::atomic<int> woken = 0;
  {
    JointOccupancyWorker worker("merger", Options(), [&] { ++woken; });
    worker.Submit(batches_[0]);
    worker.Submit(batches_[1]);
  }
  EXPECT_LE(woken.load(), 2);
}

}  // namespace
}  // namespace fleetmap

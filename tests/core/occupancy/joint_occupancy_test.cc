#include "core/occupancy/joint_occupancy.h"

#include <algorithm>
#include <cmath>

#include <gtest/gtest.h>

#include "core/occupancy/gnss_scene.h"
#include "tests/testing/gnss_batches.h"

namespace fleetmap::occupancy {
namespace {

// Two walkers of the shipped city block as two agents' batches.
class JointOccupancyTest : public ::testing::Test {
 protected:
  void SetUp() override {
    batches_ = testing::CityBlockBatches({"walker1", "walker2"}, 7);
    ASSERT_EQ(batches_.size(), 2u);
    frame_ = batches_[0].frame_id;
  }

  static JointOccupancyOptions Options() {
    JointOccupancyOptions o;
    o.particles_per_fix = 10;  // small: the test is about the mode, not the accuracy
    return o;
  }

  std::string frame_;
  std::vector<GnssReadingsBatch> batches_;
};

TEST_F(JointOccupancyTest, RunsOneLoopyBpOverEveryAgentsReadingsAndWarmStartsTheNext) {
  JointOccupancyMapper mapper("merger", Options());
  EXPECT_FALSE(mapper.Run());  // nothing yet
  ASSERT_TRUE(*mapper.Submit(batches_[0]));
  const auto one = mapper.Run();
  ASSERT_TRUE(one) << one.error();
  EXPECT_FALSE(one->warm_started);
  ASSERT_TRUE(*mapper.Submit(batches_[1]));
  EXPECT_FALSE(*mapper.Submit(batches_[1]));  // the same revision again: nothing new
  const auto both = mapper.Run();
  ASSERT_TRUE(both) << both.error();
  EXPECT_TRUE(both->warm_started);
  EXPECT_EQ(both->readings, batches_[0].readings.size() + batches_[1].readings.size());
  EXPECT_EQ(both->map.agent_id, "merger");
  EXPECT_EQ(both->map.frame_id, frame_);
  EXPECT_EQ(both->map.revision, 2u);
  EXPECT_TRUE(both->map.Validate());
  EXPECT_GT(both->map.keys.size(), one->map.keys.size());  // the second walker saw more

  // The same readings from the flat start: the warm start only shortens the
  // way (here to convergence at the paper's R_th).
  JointOccupancyOptions cold_options = Options();
  cold_options.warm_start = false;
  JointOccupancyMapper cold("merger", cold_options);
  ASSERT_TRUE(*cold.Submit(batches_[0]));
  ASSERT_TRUE(*cold.Submit(batches_[1]));
  const auto flat = cold.Run();
  ASSERT_TRUE(flat);
  EXPECT_FALSE(flat->warm_started);
  EXPECT_EQ(flat->map.keys, both->map.keys);
  const auto again = mapper.Run();  // warm from a result of these very readings
  ASSERT_TRUE(again);
  EXPECT_LT(again->iterations, flat->iterations);
  RecordProperty("cold_iterations", flat->iterations);
  RecordProperty("warm_iterations", again->iterations);
  std::size_t same_side = 0;
  for (std::size_t i = 0; i < flat->map.keys.size(); ++i) {
    same_side += (flat->map.log_odds[i] > 0.0f) == (again->map.log_odds[i] > 0.0f);
  }
  EXPECT_GE(same_side, 0.95 * static_cast<double>(flat->map.keys.size()));
}

// The priors beyond the paper reach the joint run: a prior falling to 0.2 at
// the top lowers the top layer's beliefs (few readings say anything there),
// and coupled neighbours change the map.
TEST_F(JointOccupancyTest, ThePriorsBeyondThePaperReachItsLoopyBp) {
  const auto run = [&](const JointOccupancyOptions& options) {
    JointOccupancyMapper mapper("merger", options);
    EXPECT_TRUE(*mapper.Submit(batches_[0]));
    auto r = mapper.Run();
    EXPECT_TRUE(r) << r.error();
    return r->map;
  };
  const auto top_layer_mean = [](const SparseOccupancyMap& map) {
    std::int32_t top = map.keys.front().iz;
    for (const VoxelKey& k : map.keys) top = std::max(top, k.iz);
    double sum = 0.0;
    int n = 0;
    for (std::size_t i = 0; i < map.keys.size(); ++i) {
      if (map.keys[i].iz != top) continue;
      sum += 1.0 / (1.0 + std::exp(-static_cast<double>(map.log_odds[i])));
      ++n;
    }
    return sum / n;
  };
  const SparseOccupancyMap flat = run(Options());
  JointOccupancyOptions falling = Options();
  falling.prior_top = 0.2;
  const SparseOccupancyMap low = run(falling);
  ASSERT_EQ(low.keys.size(), flat.keys.size());
  EXPECT_LT(top_layer_mean(low), top_layer_mean(flat) - 0.1);
  JointOccupancyOptions coupled = Options();
  coupled.bp.neighbour_coupling = 1.0;
  EXPECT_NE(run(coupled).log_odds, flat.log_odds);
}

TEST_F(JointOccupancyTest, BadOrForeignBatchesAreRefusedAndChangeNothing) {
  JointOccupancyMapper mapper("merger", Options());
  ASSERT_TRUE(*mapper.Submit(batches_[0]));
  const auto error = [&](GnssReadingsBatch b) {
    const auto r = mapper.Submit(std::move(b));
    return r ? std::string() : r.error();
  };
  GnssReadingsBatch b = batches_[1];
  b.frame_id = EnuFrameId(1.0, 2.0, 3.0);
  EXPECT_NE(error(b).find("is not walker1's frame"), std::string::npos) << error(b);
  b = batches_[1];
  b.readings[3].fix = 999999;
  EXPECT_NE(error(b).find("readings[3].fix 999999"), std::string::npos) << error(b);
  b = batches_[1];
  b.readings[0].elevation_deg = 91.0;
  EXPECT_NE(error(b).find("readings[0]: elevation 91"), std::string::npos) << error(b);
  b = batches_[1];
  b.readings[1].f_los = b.readings[1].f_nlos = 0.0;
  EXPECT_NE(error(b).find("readings[1]: likelihoods"), std::string::npos) << error(b);
  b = batches_[1];
  b.fixes[2].covariance(0, 1) = 5.0;
  EXPECT_NE(error(b).find("fixes[2].covariance"), std::string::npos) << error(b);
  b = batches_[1];
  b.fixes[0].position.x() = NAN;
  EXPECT_NE(error(b).find("fixes[0].position"), std::string::npos) << error(b);
  b = batches_[1];
  b.agent_id.clear();
  EXPECT_NE(error(b).find("agent_id is empty"), std::string::npos) << error(b);
  b = batches_[0];
  b.revision = 3;  // older than the one held
  EXPECT_FALSE(*mapper.Submit(b));
  ASSERT_EQ(mapper.agents().size(), 1u);
  EXPECT_EQ(mapper.agents()[0], (std::pair<std::string, std::uint64_t>{"walker1", 7}));
}

}  // namespace
}  // namespace fleetmap::occupancy

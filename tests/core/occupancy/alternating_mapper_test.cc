#include "core/occupancy/alternating_mapper.h"

#include <gtest/gtest.h>

#include "core/occupancy/gnss_scene.h"

namespace fleetmap::occupancy {
namespace {

// The shipped city block, briefly: K = 5, at most 10 iterations.
class AlternatingMapperTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto scene = ReadGnssSceneFile(FLEETMAP_SOURCE_DIR "/config/gnss/city_block.txtpb");
    ASSERT_TRUE(scene) << scene.error();
    origin_ = {scene->origin_latitude_deg, scene->origin_longitude_deg, scene->origin_height_m};
    grid_.emplace(SceneGrid(*scene));
    for (const SimulatedLog& s : SimulateGnss(*scene)) {
      logs_.push_back({s.epochs});
      truth_.insert(truth_.end(), s.truth.begin(), s.truth.end());
    }
    options_.particles_per_fix = 5;
    options_.bp.max_iterations = 10;
  }

  static std::vector<Eigen::Vector3d> Means(const std::vector<PositionEstimate>& estimates) {
    std::vector<Eigen::Vector3d> out;
    for (const PositionEstimate& e : estimates) out.push_back(e.mean);
    return out;
  }

  EnuOrigin origin_;
  std::optional<VoxelGrid> grid_;
  std::vector<ReceiverLog> logs_;
  std::vector<Eigen::Vector3d> truth_;
  GnssMapperOptions options_;
};

// Particle centres replace the fixes where given: centred on the truth with
// a few centimetres of spread, the corrected positions are the truth, while
// result.raw stays the fixes.
TEST_F(AlternatingMapperTest, ParticleCentresReplaceTheFixes) {
  const GnssMapperResult plain = RunGnssMapper(logs_, origin_, *grid_, options_);
  ASSERT_EQ(plain.raw.size(), truth_.size());
  ParticleCentres centres;
  for (std::size_t i = 0; i < plain.raw.size(); ++i) {
    centres[{plain.log_of[i], plain.epoch_of[i]}] = {truth_[i],
                                                     0.01 * 0.01 * Eigen::Matrix2d::Identity()};
  }
  const GnssMapperResult centred = RunGnssMapper(logs_, origin_, *grid_, options_, &centres);
  EXPECT_EQ(centred.raw, plain.raw);
  EXPECT_LT(MeanHorizontalError(Means(centred.corrected), truth_), 0.05);
  EXPECT_GT(MeanHorizontalError(plain.raw, truth_), 3.0);  // the fixes' 5 m DRMS
}

// One turn: shadow matching against the first map, loopy BP again from its
// positions. The first map is the plain mapper's (given or run), the
// filtered positions cover every epoch, and the second map's positions are
// much nearer the truth than the fixes (the constant-velocity filter
// averages the simulator's independent fix errors away).
TEST_F(AlternatingMapperTest, OneTurnMapsAgainFromTheFilteredPositions) {
  const GnssMapperResult plain = RunGnssMapper(logs_, origin_, *grid_, options_);
  AlternatingMapperOptions alternating;
  alternating.rounds = 0;
  const AlternatingMapperResult none =
      RunAlternatingMapper(logs_, origin_, *grid_, options_, alternating);
  ASSERT_EQ(none.maps.size(), 1u);
  EXPECT_TRUE(none.filtered.empty());
  EXPECT_EQ(none.maps[0].bp.cells, plain.bp.cells);
  EXPECT_EQ(none.maps[0].bp.p_occupied, plain.bp.p_occupied);

  alternating.rounds = 1;
  alternating.shadow.particles = 100;  // of 500: brief
  const AlternatingMapperResult one =
      RunAlternatingMapper(logs_, origin_, *grid_, options_, alternating, &plain);
  ASSERT_EQ(one.maps.size(), 2u);
  ASSERT_EQ(one.filtered.size(), 1u);
  ASSERT_EQ(one.filtered[0].size(), plain.raw.size());
  EXPECT_EQ(one.maps[0].bp.p_occupied, plain.bp.p_occupied);
  EXPECT_EQ(one.maps[1].raw, plain.raw);
  const double raw = MeanHorizontalError(plain.raw, truth_);
  const double filtered = MeanHorizontalError(Means(one.filtered[0]), truth_);
  const double remapped = MeanHorizontalError(Means(one.maps[1].corrected), truth_);
  EXPECT_LT(filtered, 0.8 * raw);
  EXPECT_LT(remapped, 0.8 * raw);
  RecordProperty("raw_m", std::to_string(raw));
  RecordProperty("filtered_m", std::to_string(filtered));
  RecordProperty("remapped_m", std::to_string(remapped));
}

}  // namespace
}  // namespace fleetmap::occupancy

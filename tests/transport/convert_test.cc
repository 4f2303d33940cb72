#include "transport/convert.h"

#include <cmath>
#include <random>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "core/io/map_file.h"
#include "tests/testing/test_maps.h"

namespace fleetmap::dds {
namespace {

using ::testing::HasSubstr;

HybridMap SampleMap() {
  std::mt19937 rng(5);
  HybridMap map = testing::RandomWorldMap(rng, 6, 20.0, 3.0, 12.0, 1.0);
  map.agent_id = "agent07";
  map.frame_id = "agent07/map";
  map.revision = 42;
  map.creation_time_unix_ns = 1'700'000'000'000'000'000;
  map.transmitters[0].kind = TransmitterKind::kVirtual;
  map.transmitters[1].kind = TransmitterKind::kPhysical;
  map.transmitters[1].clock_offset_m = 3.25;
  map.transmitters[2].particles = {{{1.0, 2.0}, 0.25}, {{1.5, 2.5}, 0.75}};
  return map;
}

// Through memory: GCC 12 at -O2 drops the round trip double -> float ->
// double of a struct's two counters when it vectorizes them (seen here).
double RoundedToFloat(double v) {
  volatile float f = static_cast<float>(v);
  return f;
}

// The map with f applied to every counter value.
template <typename F>
HybridMap WithCounters(const HybridMap& map, F f) {
  HybridMap out = map;
  out.visibility = VisibilityMap(map.visibility.hex_side_m());
  for (const VisibilityMap::Cell& cell : map.visibility.cells()) {
    std::vector<TxCounters> counters(cell.counters.begin(), cell.counters.end());
    for (TxCounters& t : counters) {
      t.seen = f(t.seen);
      t.not_seen = f(t.not_seen);
    }
    out.visibility.AddCounters(cell.cell, counters);
  }
  return out;
}

TEST(ConvertTest, AgentMapRoundTripsThroughTheIdlSample) {
  // Weighted counters (eqs. 3.9, 3.10) in thirds, which float cannot hold.
  const HybridMap original = WithCounters(SampleMap(), [](double v) { return v / 3.0 + 0.1; });
  // Counters travel as float: a map of float values comes back byte for
  // byte, any other with each counter rounded to the nearest float.
  const HybridMap map = WithCounters(original, RoundedToFloat);
  ASSERT_NE(map.visibility, original.visibility);
  for (const HybridMap& sent : {map, original}) {
    const IdlAgentMap sample(sent);
    Result<HybridMap> back = FromIdl(sample.sample().hybrid_map, "agent07");
    ASSERT_TRUE(back) << back.error();
    EXPECT_EQ(back->visibility, map.visibility);
  }
  const IdlAgentMap sample(map);
  EXPECT_STREQ(sample.sample().agent_id, "agent07");
  EXPECT_EQ(sample.sample().hybrid_map.visibility.q._length, map.visibility.num_cells());
  Result<HybridMap> back = FromIdl(sample.sample().hybrid_map, IdlString(sample.sample().agent_id));
  ASSERT_TRUE(back) << back.error();
  // Equal to what a map file holds: byte for byte the same protobuf.
  EXPECT_EQ(ToProto(*back).SerializeAsString(), ToProto(map).SerializeAsString());
  EXPECT_EQ(back->transmitters[1].clock_offset_m, 3.25);
  EXPECT_FALSE(back->transmitters[0].clock_offset_m.has_value());
  EXPECT_EQ(back->transmitters[2].particles.size(), 2u);
  EXPECT_EQ(back->visibility, map.visibility);
}

TEST(ConvertTest, AnEmptyMapRoundTrips) {
  HybridMap map;
  map.agent_id = "a";
  map.revision = 1;
  map.visibility = VisibilityMap(0.5);
  const IdlAgentMap sample(map);
  Result<HybridMap> back = FromIdl(sample.sample().hybrid_map, "a");
  ASSERT_TRUE(back) << back.error();
  EXPECT_TRUE(back->transmitters.empty());
  EXPECT_EQ(back->visibility.hex_side_m(), 0.5);
}

// Copies of the sample's arrays that a test may break.
struct Mutable {
  explicit Mutable(const fleetmap_dds_HybridMap& s) : sample(s) {
    q.assign(s.visibility.q._buffer, s.visibility.q._buffer + s.visibility.q._length);
    seen.assign(s.visibility.seen._buffer, s.visibility.seen._buffer + s.visibility.seen._length);
    sample.visibility.q._buffer = q.data();
    sample.visibility.seen._buffer = seen.data();
  }
  fleetmap_dds_HybridMap sample;
  std::vector<std::int32_t> q;
  std::vector<float> seen;
};

TEST(ConvertTest, MalformedSamplesNameTheField) {
  const HybridMap map = SampleMap();
  const IdlAgentMap good(map);
  {
    Mutable m(good.sample().hybrid_map);
    m.sample.visibility.q._length -= 1;
    const auto r = FromIdl(m.sample, "agent07");
    ASSERT_FALSE(r);
    EXPECT_THAT(r.error(), HasSubstr("visibility.q/r/num_counters: lengths"));
  }
  {
    Mutable m(good.sample().hybrid_map);
    m.sample.visibility.seen._length -= 1;
    const auto r = FromIdl(m.sample, "agent07");
    ASSERT_FALSE(r);
    EXPECT_THAT(r.error(), HasSubstr("but num_counters sums to"));
  }
  {
    Mutable m(good.sample().hybrid_map);
    m.seen[3] = std::nanf("");
    const auto r = FromIdl(m.sample, "agent07");
    ASSERT_FALSE(r);
    EXPECT_THAT(r.error(), HasSubstr("nan"));
  }
  {
    Mutable m(good.sample().hybrid_map);
    m.seen[0] = -1.0f;
    EXPECT_FALSE(FromIdl(m.sample, "agent07"));
  }
  {  // a counter beyond float's range arrives as infinity, and is refused
    HybridMap huge = map;
    const VisibilityMap::Cell& first = huge.visibility.cells().front();
    huge.visibility.AddCounters(first.cell, {{TxCounters{first.counters.front().id, 1e39, 0.0}}});
    const auto r = FromIdl(IdlAgentMap(huge).sample().hybrid_map, "agent07");
    ASSERT_FALSE(r);
    EXPECT_THAT(r.error(), HasSubstr("value inf is not finite"));
  }
  {
    fleetmap_dds_HybridMap s = good.sample().hybrid_map;
    std::vector<fleetmap_dds_Transmitter> txs(s.transmitters._buffer,
                                              s.transmitters._buffer + s.transmitters._length);
    txs[0].kind = 7;
    s.transmitters._buffer = txs.data();
    const auto r = FromIdl(s, "agent07");
    ASSERT_FALSE(r);
    EXPECT_THAT(r.error(), HasSubstr("transmitters[0].kind"));
    txs[0].kind = 0;
    txs[1].id = txs[0].id;  // duplicated id
    EXPECT_FALSE(FromIdl(s, "agent07"));
    txs[1].id = 999999;  // counters now name an unknown transmitter
    const auto unknown = FromIdl(s, "agent07");
    ASSERT_FALSE(unknown);
  }
}

TEST(ConvertTest, OccupancyMapsRoundTripAndMalformedOnesAreRefused) {
  occupancy::SparseOccupancyMap map;
  map.agent_id = "walker1";
  map.frame_id = occupancy::EnuFrameId(48.137, 11.575, 560.0);
  map.revision = 9;
  map.resolution_m = 5.0;
  map.prior_log_odds = -1.386f;
  map.keys = {{-3, 4, 0}, {-3, 4, 1}, {7, -2, 5}};
  map.log_odds = {0.5f, -2.0f, 3.25f};
  const IdlOccupancyMap sample(map);
  const auto back = FromIdl(sample.sample());
  ASSERT_TRUE(back) << back.error();
  EXPECT_EQ(back->agent_id, "walker1");
  EXPECT_EQ(back->frame_id, map.frame_id);
  EXPECT_EQ(back->revision, 9u);
  EXPECT_EQ(back->keys, map.keys);
  EXPECT_EQ(back->log_odds, map.log_odds);
  EXPECT_EQ(back->prior_log_odds, map.prior_log_odds);

  fleetmap_dds_OccupancyMap broken = sample.sample();
  broken.iz._length = 2;
  const auto lengths = FromIdl(broken);
  ASSERT_FALSE(lengths);
  EXPECT_THAT(lengths.error(), HasSubstr("lengths 3, 3, 2 and 3 differ"));
  broken = sample.sample();
  broken.resolution_m = -1.0;
  EXPECT_THAT(FromIdl(broken).error(), HasSubstr("resolution_m"));

  const std::vector<occupancy::SparseOccupancyMap> agents{map};
  const IdlMergedOccupancy merged(map, agents);
  EXPECT_EQ(merged.sample().agent_ids._length, 1u);
  EXPECT_EQ(IdlString(merged.sample().agent_ids._buffer[0]), "walker1");
  EXPECT_EQ(merged.sample().agent_revisions._buffer[0], 9u);
  EXPECT_TRUE(FromIdl(merged.sample().occupancy));
}

TEST(ConvertTest, GnssReadingsRoundTripAndMalformedOnesAreRefused) {
  occupancy::GnssReadingsBatch batch;
  batch.agent_id = "walker2";
  batch.frame_id = occupancy::EnuFrameId(48.137, 11.575, 560.0);
  batch.revision = 12;
  batch.fixes.push_back({{1.0, -2.0, 1.5}, Eigen::Matrix2d::Identity() * 25.0});
  Eigen::Matrix2d c;
  c << 4.0, 0.5, 0.5, 9.0;
  batch.fixes.push_back({{3.0, 4.0, 1.4}, c});
  batch.readings = {{0, 35.0, 120.0, 0.02, 0.001}, {1, 62.5, 300.0, 0.0001, 0.03}};
  const IdlGnssReadings sample(batch);
  const auto back = FromIdl(sample.sample());
  ASSERT_TRUE(back) << back.error();
  EXPECT_EQ(back->agent_id, "walker2");
  EXPECT_EQ(back->frame_id, batch.frame_id);
  EXPECT_EQ(back->revision, 12u);
  ASSERT_EQ(back->fixes.size(), 2u);
  EXPECT_EQ(back->fixes[1].position, batch.fixes[1].position);
  EXPECT_EQ(back->fixes[1].covariance, c);
  ASSERT_EQ(back->readings.size(), 2u);
  EXPECT_EQ(back->readings[1].fix, 1u);
  EXPECT_EQ(back->readings[1].azimuth_deg, 300.0);
  EXPECT_EQ(back->readings[1].f_nlos, 0.03);

  fleetmap_dds_GnssReadings broken = sample.sample();
  std::vector<fleetmap_dds_GnssReading> bad(broken.readings._buffer,
                                            broken.readings._buffer + broken.readings._length);
  bad[1].fix = 2;
  broken.readings._buffer = bad.data();
  const auto unknown = FromIdl(broken);
  ASSERT_FALSE(unknown);
  EXPECT_THAT(unknown.error(), HasSubstr("walker2 revision 12: readings[1].fix 2"));
  broken = sample.sample();
  std::vector<fleetmap_dds_GnssFix> fixes(broken.fixes._buffer,
                                          broken.fixes._buffer + broken.fixes._length);
  fixes[0].cov_yy = -1.0;
  broken.fixes._buffer = fixes.data();
  EXPECT_THAT(FromIdl(broken).error(), HasSubstr("fixes[0].covariance"));

  const std::vector<std::pair<std::string, std::uint64_t>> agents{{"walker1", 3}, {"walker2", 12}};
  occupancy::SparseOccupancyMap fused;
  fused.agent_id = "merger";
  fused.frame_id = batch.frame_id;
  fused.resolution_m = 5.0;
  const IdlMergedOccupancy merged(fused, agents);
  ASSERT_EQ(merged.sample().agent_ids._length, 2u);
  EXPECT_EQ(IdlString(merged.sample().agent_ids._buffer[1]), "walker2");
  EXPECT_EQ(merged.sample().agent_revisions._buffer[1], 12u);
}

}  // namespace
}  // namespace fleetmap::dds

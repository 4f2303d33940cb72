#include "tests/testing/gnss_batches.h"

#include <gtest/gtest.h>

#include "core/occupancy/gnss_mapper.h"
#include "core/occupancy/gnss_scene.h"
#include "core/occupancy/sparse_occupancy.h"

namespace fleetmap::testing {

std::vector<occupancy::GnssReadingsBatch> CityBlockBatches(const std::set<std::string>& receivers,
                                                           std::uint64_t revision) {
  using namespace occupancy;
  std::vector<GnssReadingsBatch> batches;
  const auto scene = ReadGnssSceneFile(FLEETMAP_SOURCE_DIR "/config/gnss/city_block.txtpb");
  EXPECT_TRUE(scene) << scene.error();
  if (!scene) return batches;
  const EnuOrigin origin{scene->origin_latitude_deg, scene->origin_longitude_deg,
                         scene->origin_height_m};
  const GnssMapperOptions mapper;
  for (const SimulatedLog& log : SimulateGnss(*scene)) {
    if (!receivers.contains(log.receiver_id)) continue;
    const PreparedLog p = PrepareLog(log.epochs, origin, mapper.readings, mapper.covariance, true);
    GnssReadingsBatch b = ReadingsBatch(p, p.usable.size(), mapper.covariance);
    b.agent_id = log.receiver_id;
    b.frame_id = EnuFrameId(origin.latitude_deg, origin.longitude_deg, origin.height_m);
    b.revision = revision;
    batches.push_back(std::move(b));
  }
  return batches;
}

}  // namespace fleetmap::testing

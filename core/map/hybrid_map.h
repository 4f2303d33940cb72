#ifndef FLEETMAP_CORE_MAP_HYBRID_MAP_H_
#define FLEETMAP_CORE_MAP_HYBRID_MAP_H_

#include <cstdint>
#include <string>
#include <vector>

#include "core/map/transmitter.h"
#include "core/visibility/visibility_map.h"

namespace fleetmap {

// The hybrid map of thesis 3.2: the Channel-SLAM feature map (transmitters)
// plus the hexagon visibility map, all in the frame named frame_id.
struct HybridMap {
  std::string frame_id;
  std::string agent_id;
  std::uint64_t revision = 0;
  std::int64_t creation_time_unix_ns = 0;
  std::vector<Transmitter> transmitters;
  VisibilityMap visibility{1.0};

  // The transmitter with this id, or nullptr.
  const Transmitter* FindTransmitter(TransmitterId id) const;
  // The largest transmitter id + 1 (0 for no transmitters).
  TransmitterId NextFreeId() const;
};

// The whole map (transmitters and visibility map) moved by target_from_source
// (3.3.2 step 2). Metadata is kept.
HybridMap TransformHybridMap(const HybridMap& map, const Rigid2d& target_from_source);

}  // namespace fleetmap

#endif  // FLEETMAP_CORE_MAP_HYBRID_MAP_H_

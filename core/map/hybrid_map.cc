#include "core/map/hybrid_map.h"

#include <algorithm>

namespace fleetmap {

const Transmitter* HybridMap::FindTransmitter(TransmitterId id) const {
  const auto it = std::find_if(transmitters.begin(), transmitters.end(),
                               [id](const Transmitter& t) { return t.id == id; });
  return it == transmitters.end() ? nullptr : &*it;
}

TransmitterId HybridMap::NextFreeId() const {
  TransmitterId next = 0;
  for (const Transmitter& t : transmitters) next = std::max(next, t.id + 1);
  return next;
}

HybridMap TransformHybridMap(const HybridMap& map, const Rigid2d& target_from_source) {
  HybridMap moved{map.frame_id, map.agent_id,
                  map.revision, map.creation_time_unix_ns,
                  {},           TransformVisibilityMap(map.visibility, target_from_source)};
  moved.transmitters.reserve(map.transmitters.size());
  for (const Transmitter& t : map.transmitters) {
    moved.transmitters.push_back(TransformTransmitter(t, target_from_source));
  }
  return moved;
}

}  // namespace fleetmap

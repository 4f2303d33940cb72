#ifndef FLEETMAP_CORE_COMMON_ASSOCIATION_H_
#define FLEETMAP_CORE_COMMON_ASSOCIATION_H_

#include <cstdint>

namespace fleetmap {

// Identifier of a transmitter, unique within one map.
using TransmitterId = std::uint32_t;

// A correspondence between a transmitter of the user map and one of the prior
// map (thesis 3.3.1): both are believed to be the same physical or virtual
// transmitter.
struct Association {
  TransmitterId user_id = 0;
  TransmitterId prior_id = 0;

  friend bool operator==(const Association&, const Association&) = default;
  friend auto operator<=>(const Association&, const Association&) = default;
};

}  // namespace fleetmap

#endif  // FLEETMAP_CORE_COMMON_ASSOCIATION_H_

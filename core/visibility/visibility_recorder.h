#ifndef FLEETMAP_CORE_VISIBILITY_VISIBILITY_RECORDER_H_
#define FLEETMAP_CORE_VISIBILITY_VISIBILITY_RECORDER_H_

#include <optional>
#include <span>
#include <utility>

#include <absl/container/flat_hash_map.h>

#include "core/visibility/visibility_map.h"

namespace fleetmap {

// The visibility counters V_Y, V_N of one trajectory (one user particle),
// kept with the rule of thesis 3.1: "only increased whenever a particle
// enters a new hexagon or, while being in the same hexagon, the visibility
// transmitter state changes", so that standing still adds nothing and the map
// does not depend on the update rate.
//
// Decisions (docs/method.md): on entering a hexagon every known transmitter
// is counted, seen or not seen; inside the same hexagon only the
// transmitters whose state changed are counted, and a transmitter that
// becomes known there counts as changed (from unknown).
class VisibilityRecorder {
 public:
  explicit VisibilityRecorder(double hex_side_m) : map_(hex_side_m) {}

  // One time instant: the position in the map frame, the transmitters known
  // so far and, among them, those seen now. seen must be a subset of known.
  void Observe(const Eigen::Vector2d& position, std::span<const TransmitterId> known,
               std::span<const TransmitterId> seen);

  const VisibilityMap& map() const { return map_; }

 private:
  VisibilityMap map_;
  std::optional<HexCell> current_;
  absl::flat_hash_map<TransmitterId, bool> state_;  // last counted state in current_
};

// Eqs. 3.9, 3.10: the weighted counters W = sum_i w_i V_i over the user
// particles' maps (all of one hex size), with the particles' weights.
VisibilityMap MergeParticleMaps(std::span<const std::pair<const VisibilityMap*, double>> maps);

}  // namespace fleetmap

#endif  // FLEETMAP_CORE_VISIBILITY_VISIBILITY_RECORDER_H_

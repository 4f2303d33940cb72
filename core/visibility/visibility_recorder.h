#ifndef FLEETMAP_CORE_VISIBILITY_VISIBILITY_RECORDER_H_
#define FLEETMAP_CORE_VISIBILITY_VISIBILITY_RECORDER_H_

#include <optional>
#include <span>
#include <utility>
#include <vector>

#include <absl/container/flat_hash_map.h>
#include <absl/container/flat_hash_set.h>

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
//
// With count_before_first_sighting, a transmitter that becomes known is
// counted as not seen in every hexagon entered before, once per entry, as
// if it had been known from the start: a signal component is detected when
// its transmitter is in view, whether or not the map knows it yet, so its
// absence before its first detection is an observation too (the literal
// reading of 3.1, "the number of times that the j-th transmitter has been
// seen and not seen while the i-th user particle was located in the h-th
// hexagon"; docs/method.md).
class VisibilityRecorder {
 public:
  explicit VisibilityRecorder(double hex_side_m, bool count_before_first_sighting = false)
      : map_(hex_side_m), count_before_first_sighting_(count_before_first_sighting) {}

  // One time instant: the position in the map frame, the transmitters known
  // so far and, among them, those seen now. seen must be a subset of known.
  void Observe(const Eigen::Vector2d& position, std::span<const TransmitterId> known,
               std::span<const TransmitterId> seen);

  const VisibilityMap& map() const { return map_; }

 private:
  VisibilityMap map_;
  bool count_before_first_sighting_;
  std::optional<HexCell> current_;
  absl::flat_hash_map<TransmitterId, bool> state_;  // last counted state in current_
  // With count_before_first_sighting_: entries per hexagon so far, in the
  // order first entered (so that the map's cells are made in an order that
  // does not depend on a hash), and the transmitters known so far.
  std::vector<std::pair<HexCell, int>> entries_;
  absl::flat_hash_set<TransmitterId> known_;
};

// Eqs. 3.9, 3.10: the weighted counters W = sum_i w_i V_i over the user
// particles' maps (all of one hex size), with the particles' weights.
VisibilityMap MergeParticleMaps(std::span<const std::pair<const VisibilityMap*, double>> maps);

}  // namespace fleetmap

#endif  // FLEETMAP_CORE_VISIBILITY_VISIBILITY_RECORDER_H_

#ifndef FLEETMAP_MERGER_PENDING_MAPS_H_
#define FLEETMAP_MERGER_PENDING_MAPS_H_

#include <chrono>
#include <condition_variable>
#include <cstddef>
#include <cstdint>
#include <map>
#include <mutex>
#include <string>
#include <vector>

#include "merger/fleet_merger.h"

namespace fleetmap {

// Decoded agent maps on their way from the merger's decoding thread to its
// merging loop (docs/merger.md, "Two threads"): at most one map per agent,
// its highest revision, and every sample refused while decoding, in order.
//
// Holding one map per agent is what the DDS reader does too (KEEP_LAST 1):
// a revision that a newer one of the same agent overtakes before the loop
// takes it is never merged, exactly as if both had arrived in one batch
// (FleetMerger::Submit stores the newer). A lower or equal revision
// arriving after a higher one is dropped here, as Submit would drop it.
//
// Thread safe.
class PendingMaps {
 public:
  struct Refused {
    std::string agent_id;
    std::uint64_t revision = 0;
    std::string reason;  // names the field and the value
  };
  struct Batch {
    std::vector<PreparedAgentMap> maps;  // in agent id order
    std::vector<Refused> refused;        // in the order they were refused
    std::size_t overtaken = 0;           // maps replaced or dropped since the last Take
  };

  // Keeps map unless the agent's pending map has a revision >= its own.
  void Put(PreparedAgentMap map);
  void Refuse(Refused refused);
  // Everything pending; empty when nothing is.
  Batch Take();
  bool empty() const;
  // Waits up to `timeout` until nothing is pending (a Take took it); true
  // when nothing is. The decoding thread waits so before it takes the next
  // samples: it decodes one batch ahead of the merging loop, not revisions
  // that newer ones would overtake before the loop gets to them (those stay
  // in the DDS reader, which keeps one sample per agent, undecoded).
  bool WaitUntilEmpty(std::chrono::milliseconds timeout);

 private:
  mutable std::mutex mutex_;
  std::condition_variable taken_;
  std::map<std::string, PreparedAgentMap> maps_;
  std::vector<Refused> refused_;
  std::size_t overtaken_ = 0;
};

}  // namespace fleetmap

#endif  // FLEETMAP_MERGER_PENDING_MAPS_H_

#ifndef FLEETMAP_MERGER_MAP_DECODER_H_
#define FLEETMAP_MERGER_MAP_DECODER_H_

// The merger's decoding thread (docs/merger.md, "Two threads"). It takes the
// agents' map samples as they arrive, converts and checks each
// (dds::FromIdl, CheckAgentMap) and leaves the maps, and the reasons for the
// samples it refused, in a PendingMaps; then it calls on_ready, with which
// the merging loop wakes its waitset. Decoding a 10^4-cell sample takes
// 1-3 ms, a third of an update's time on the merging loop before: now the
// next batch is decoded while the last one is merged. It stays one batch
// ahead: it takes new samples only once the loop has taken what it left
// (PendingMaps::WaitUntilEmpty), so that under overload the revisions that
// newer ones overtake are dropped undecoded by the reader (KEEP_LAST 1), as
// before, instead of being decoded for nothing.
//
// The thread owns no state of the merger: it reads the reader (a Cyclone
// entity, thread safe) and writes only into the PendingMaps.

#include <atomic>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>

#include "core/common/result.h"
#include "idl/fleetmap.h"
#include "merger/fleet_merger.h"
#include "merger/pending_maps.h"
#include "transport/dds_entity.h"

namespace fleetmap {

class AgentMapDecoder {
 public:
  // Starts the thread, which waits on a waitset of its own with the
  // reader's condition attached (attach it to no other waitset). reader,
  // pending and on_ready must outlive the decoder.
  static Result<std::unique_ptr<AgentMapDecoder>> Start(
      const dds::Participant& participant, const dds::Reader<fleetmap_dds_AgentMap>& reader,
      MergerOptions options, PendingMaps& pending, std::function<void()> on_ready);
  // Stops the thread (after the sample it is decoding) and joins it.
  ~AgentMapDecoder();
  AgentMapDecoder(const AgentMapDecoder&) = delete;
  AgentMapDecoder& operator=(const AgentMapDecoder&) = delete;

  // Why the thread stopped on its own (a failed DDS call), if it did; it
  // calls on_ready when it does.
  std::optional<std::string> error() const;

 private:
  AgentMapDecoder(dds::WaitSet waitset, const dds::Reader<fleetmap_dds_AgentMap>& reader,
                  MergerOptions options, PendingMaps& pending, std::function<void()> on_ready);
  void Loop();

  dds::WaitSet waitset_;
  const dds::Reader<fleetmap_dds_AgentMap>& reader_;
  const MergerOptions options_;
  PendingMaps& pending_;
  std::function<void()> on_ready_;
  std::atomic<bool> stop_{false};
  mutable std::mutex mutex_;
  std::optional<std::string> error_;
  std::thread thread_;  // last: started once everything above is in place
};

}  // namespace fleetmap

#endif  // FLEETMAP_MERGER_MAP_DECODER_H_

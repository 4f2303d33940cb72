#include "merger/map_decoder.h"

#include <chrono>
#include <utility>

#include <spdlog/spdlog.h>

#include "transport/convert.h"

namespace fleetmap {

Result<std::unique_ptr<AgentMapDecoder>> AgentMapDecoder::Start(
    const dds::Participant& participant, const dds::Reader<fleetmap_dds_AgentMap>& reader,
    MergerOptions options, PendingMaps& pending, std::function<void()> on_ready) {
  auto waitset = dds::WaitSet::Create(participant);
  if (!waitset) return std::unexpected(waitset.error());
  if (Status s = waitset->Attach(reader.condition()); !s) return std::unexpected(s.error());
  return std::unique_ptr<AgentMapDecoder>(new AgentMapDecoder(
      std::move(*waitset), reader, std::move(options), pending, std::move(on_ready)));
}

AgentMapDecoder::AgentMapDecoder(dds::WaitSet waitset,
                                 const dds::Reader<fleetmap_dds_AgentMap>& reader,
                                 MergerOptions options, PendingMaps& pending,
                                 std::function<void()> on_ready)
    : waitset_(std::move(waitset)),
      reader_(reader),
      options_(std::move(options)),
      pending_(pending),
      on_ready_(std::move(on_ready)),
      thread_([this] { Loop(); }) {}

AgentMapDecoder::~AgentMapDecoder() {
  stop_.store(true);
  waitset_.Wake();
  thread_.join();
}

std::optional<std::string> AgentMapDecoder::error() const {
  const std::lock_guard lock(mutex_);
  return error_;
}

void AgentMapDecoder::Loop() {
  const auto fail = [this](std::string why) {
    {
      const std::lock_guard lock(mutex_);
      error_ = std::move(why);
    }
    on_ready_();
  };
  while (!stop_.load()) {
    // The timeout only bounds how long a lost wake could delay the stop.
    auto woke = waitset_.Wait(std::chrono::milliseconds(200));
    if (!woke) return fail(woke.error());
    waitset_.ClearWake();
    // One batch ahead of the merging loop (PendingMaps::WaitUntilEmpty).
    while (!stop_.load() && !pending_.WaitUntilEmpty(std::chrono::milliseconds(50))) {
    }
    // Up to one reader batch per round (one dds_take: at most one sample
    // per agent, KEEP_LAST 1), handed over as soon as it is decoded.
    const auto start = std::chrono::steady_clock::now();
    int decoded = 0;
    auto taken = reader_.Take(
        [&](const fleetmap_dds_AgentMap& sample, const dds::SampleMeta& meta) {
          if (!meta.valid_data || stop_.load()) return;
          const std::string agent = dds::IdlString(sample.agent_id);
          const std::uint64_t revision = sample.hybrid_map.revision;
          Result<HybridMap> map = dds::FromIdl(sample.hybrid_map, agent);
          std::optional<std::string> refused =
              map ? CheckAgentMap(*map, options_) : std::optional<std::string>(map.error());
          if (refused) {
            pending_.Refuse({agent, revision, std::move(*refused)});
          } else {
            // The check stage's side of the map made here, not on the
            // merging thread.
            pending_.Put(PrepareAgentMap(std::move(*map), options_.matching));
            ++decoded;
          }
        },
        dds::Reader<fleetmap_dds_AgentMap>::kBatch);
    if (!taken) return fail(taken.error());
    if (*taken == 0) continue;
    spdlog::debug(
        "{} maps decoded in {:.1f} ms", decoded,
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
            .count());
    on_ready_();
  }
}

}  // namespace fleetmap

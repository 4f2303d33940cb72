#ifndef FLEETMAP_TRANSPORT_HEARTBEAT_MONITOR_H_
#define FLEETMAP_TRANSPORT_HEARTBEAT_MONITOR_H_

#include <chrono>
#include <map>
#include <string>
#include <vector>

namespace fleetmap::dds {

// Which agents are alive, judged by the age of their last status heartbeat
// (fleetmap/agent_status, one every kStatusPeriod): an agent is lost when
// none came for a lease. Why not DDS liveliness alone: Cyclone DDS 0.10.2
// does not always hand a reader the NOT_ALIVE instance state when a
// writer's AUTOMATIC liveliness lease expires (seen on loopback with a
// stopped agent in 2 of 4 runs, and in every run of a cut LAN link,
// tests/scripts/lan_test.sh), so a merger relying on it never noticed an
// agent that went silent. The instance state, where it does arrive (always
// for an agent that exits: its writer unregisters), is taken with
// Unregistered(), whichever of the two comes first.
// Not thread-safe; the caller passes the time.
class HeartbeatMonitor {
 public:
  using Clock = std::chrono::steady_clock;

  explicit HeartbeatMonitor(Clock::duration lease) : lease_(lease) {}

  // A heartbeat of `id` at `now`. True when `id` was not alive before: heard
  // of for the first time, or again after it was lost or unregistered.
  bool Heard(const std::string& id, Clock::time_point now);

  // `id`'s status instance is no longer alive (its writer unregistered, or
  // DDS saw its liveliness lapse or its deadline missed). True when it was
  // alive.
  bool Unregistered(const std::string& id);

  // The agents alive until now whose last heartbeat is more than a lease
  // before `now`, in id order; each is reported once, until heard again.
  std::vector<std::string> Expire(Clock::time_point now);

  bool alive(const std::string& id) const;
  Clock::duration lease() const { return lease_; }

 private:
  struct Agent {
    Clock::time_point last;
    bool alive = false;
  };
  Clock::duration lease_;
  std::map<std::string, Agent> agents_;
};

}  // namespace fleetmap::dds

#endif  // FLEETMAP_TRANSPORT_HEARTBEAT_MONITOR_H_

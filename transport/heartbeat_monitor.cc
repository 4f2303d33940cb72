#include "transport/heartbeat_monitor.h"

namespace fleetmap::dds {

bool HeartbeatMonitor::Heard(const std::string& id, Clock::time_point now) {
  Agent& a = agents_[id];
  const bool was_alive = a.alive;
  a.last = now;
  a.alive = true;
  return !was_alive;
}

bool HeartbeatMonitor::Unregistered(const std::string& id) {
  const auto it = agents_.find(id);
  if (it == agents_.end() || !it->second.alive) return false;
  it->second.alive = false;
  return true;
}

std::vector<std::string> HeartbeatMonitor::Expire(Clock::time_point now) {
  std::vector<std::string> lost;
  for (auto& [id, a] : agents_) {
    if (a.alive && now - a.last > lease_) {
      a.alive = false;
      lost.push_back(id);
    }
  }
  return lost;
}

bool HeartbeatMonitor::alive(const std::string& id) const {
  const auto it = agents_.find(id);
  return it != agents_.end() && it->second.alive;
}

}  // namespace fleetmap::dds

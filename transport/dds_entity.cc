#include "transport/dds_entity.h"

#include <algorithm>
#include <cstdlib>
#include <filesystem>

#include <fmt/format.h>

#include "core/io/install_paths.h"

namespace fleetmap::dds {

std::string DdsError(std::string_view call, dds_return_t rc) {
  return fmt::format("{}: {} (DDS return code {})", call, dds_strretcode(rc), rc);
}

void Entity::Reset() {
  if (handle_ > 0) {
    // A child already deleted with its parent reports DDS_RETCODE_BAD_PARAMETER
    // or ALREADY_DELETED; nothing else can fail here and a destructor cannot
    // report, so the code is dropped on purpose.
    (void)dds_delete(handle_);
  }
  handle_ = 0;
}

Result<Entity> MakeEntity(std::string_view call, dds_entity_t rc) {
  if (rc < 0) return std::unexpected(DdsError(call, rc));
  return Entity(rc);
}

std::string UseDefaultDdsConfig() {
  if (const char* uri = std::getenv("CYCLONEDDS_URI"); uri != nullptr && *uri != '\0') {
    return uri;
  }
  const std::filesystem::path path = ConfigDir() / "cyclonedds-localhost.xml";
  const std::string uri = "file://" + path.string();
  ::setenv("CYCLONEDDS_URI", uri.c_str(), 1);
  return uri;
}

Status CheckDdsConfig(const std::string& xml, dds_domainid_t domain, const std::string& source) {
  const dds_entity_t d = dds_create_domain(domain, xml.c_str());
  if (d < 0) {
    return std::unexpected(source + ": not a valid Cyclone DDS configuration (" +
                           DdsError("dds_create_domain", d) + ")");
  }
  const dds_return_t rc = dds_delete(d);
  if (rc < 0) return std::unexpected(source + ": " + DdsError("dds_delete(domain)", rc));
  return {};
}

Result<Participant> Participant::Create(dds_domainid_t domain) {
  UseDefaultDdsConfig();
  Participant p;
  auto e = MakeEntity(fmt::format("dds_create_participant(domain {})", domain),
                      dds_create_participant(domain, nullptr, nullptr));
  if (!e) return std::unexpected(e.error());
  p.participant_ = std::move(*e);
  return p;
}

Result<WaitSet> WaitSet::Create(const Participant& participant) {
  WaitSet w;
  auto ws = MakeEntity("dds_create_waitset", dds_create_waitset(participant.get()));
  if (!ws) return std::unexpected(ws.error());
  w.waitset_ = std::move(*ws);
  auto guard =
      MakeEntity("dds_create_guardcondition", dds_create_guardcondition(participant.get()));
  if (!guard) return std::unexpected(guard.error());
  w.guard_ = std::move(*guard);
  if (Status s = w.Attach(w.guard_.get()); !s) return std::unexpected(s.error());
  return w;
}

Status WaitSet::Attach(dds_entity_t entity) {
  const dds_return_t rc = dds_waitset_attach(waitset_.get(), entity, entity);
  if (rc < 0) return std::unexpected(DdsError("dds_waitset_attach", rc));
  return {};
}

Result<int> WaitSet::Wait(std::chrono::nanoseconds timeout) const {
  const dds_return_t rc = dds_waitset_wait(waitset_.get(), nullptr, 0, ToDdsDuration(timeout));
  if (rc < 0) return std::unexpected(DdsError("dds_waitset_wait", rc));
  return static_cast<int>(rc);
}

Result<std::unique_ptr<DeadlineMisses>> DeadlineMisses::Create(dds_entity_t reader) {
  std::unique_ptr<DeadlineMisses> misses(new DeadlineMisses(reader));
  std::unique_ptr<dds_listener_t, decltype(&dds_delete_listener)> listener(
      dds_create_listener(misses.get()), &dds_delete_listener);
  if (!listener) return std::unexpected("dds_create_listener: out of memory");
  dds_lset_requested_deadline_missed(listener.get(), &DeadlineMisses::OnMissed);
  // dds_set_listener copies the listener: ours is freed on return.
  if (const dds_return_t rc = dds_set_listener(reader, listener.get()); rc < 0) {
    return std::unexpected(DdsError("dds_set_listener(requested_deadline_missed)", rc));
  }
  return misses;
}

DeadlineMisses::~DeadlineMisses() {
  // Fails only where the reader is gone already, and with it the listener;
  // a destructor cannot report, so the code is dropped on purpose.
  (void)dds_set_listener(reader_, nullptr);
}

void DeadlineMisses::OnMissed(dds_entity_t, dds_requested_deadline_missed_status_t status,
                              void* self) {
  auto* misses = static_cast<DeadlineMisses*>(self);
  const std::lock_guard lock(misses->mu_);
  std::vector<dds_instance_handle_t>& missed = misses->missed_;
  if (std::find(missed.begin(), missed.end(), status.last_instance_handle) == missed.end()) {
    missed.push_back(status.last_instance_handle);
  }
}

std::vector<dds_instance_handle_t> DeadlineMisses::Take() {
  const std::lock_guard lock(mu_);
  return std::exchange(missed_, {});
}

}  // namespace fleetmap::dds

#ifndef FLEETMAP_TRANSPORT_DDS_ENTITY_H_
#define FLEETMAP_TRANSPORT_DDS_ENTITY_H_

#include <algorithm>
#include <chrono>
#include <functional>
#include <limits>
#include <memory>
#include <mutex>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <dds/dds.h>

#include "core/common/result.h"

// A thin RAII layer over Cyclone DDS's C API (docs/dds.md). Every handle is
// owned by exactly one object and deleted with it; every return code is
// checked and turned into a Status whose message names the call.
namespace fleetmap::dds {

// "dds_create_writer(fleetmap/agent_map): Bad parameter" for a negative rc.
std::string DdsError(std::string_view call, dds_return_t rc);

// Owns a dds_entity_t (participant, topic, reader, writer, condition,
// waitset); dds_delete on destruction. Move-only.
class Entity {
 public:
  Entity() = default;
  explicit Entity(dds_entity_t handle) : handle_(handle) {}
  Entity(Entity&& other) noexcept : handle_(std::exchange(other.handle_, 0)) {}
  Entity& operator=(Entity&& other) noexcept {
    if (this != &other) {
      Reset();
      handle_ = std::exchange(other.handle_, 0);
    }
    return *this;
  }
  Entity(const Entity&) = delete;
  Entity& operator=(const Entity&) = delete;
  ~Entity() { Reset(); }

  dds_entity_t get() const { return handle_; }
  explicit operator bool() const { return handle_ > 0; }
  void Reset();

 private:
  dds_entity_t handle_ = 0;
};

// Wraps a handle-returning call: an Entity, or the call's error.
Result<Entity> MakeEntity(std::string_view call, dds_entity_t rc);

// Owns a dds_qos_t*. Move-only.
class Qos {
 public:
  Qos() : qos_(dds_create_qos()) {}
  Qos(Qos&& other) noexcept : qos_(std::exchange(other.qos_, nullptr)) {}
  Qos& operator=(Qos&& other) noexcept {
    std::swap(qos_, other.qos_);
    return *this;
  }
  Qos(const Qos&) = delete;
  Qos& operator=(const Qos&) = delete;
  ~Qos() {
    if (qos_ != nullptr) dds_delete_qos(qos_);
  }
  dds_qos_t* get() const { return qos_; }

 private:
  dds_qos_t* qos_;
};

// Points CYCLONEDDS_URI at config/cyclonedds-localhost.xml unless the user
// set it (the loopback-only default of every fleetmap binary). Returns the
// URI in effect.
std::string UseDefaultDdsConfig();

// Validates a Cyclone DDS XML configuration the way Cyclone reads it: creates
// domain `domain` of this process with it and deletes it again. Unknown
// elements and bad values are errors (Cyclone logs the details to stderr).
// It opens sockets as configured: use it on loopback configurations only.
Status CheckDdsConfig(const std::string& xml, dds_domainid_t domain, const std::string& source);

// A domain participant. Entities created from it must be destroyed before it
// (declare them after it); deleting it would delete them anyway.
class Participant {
 public:
  static Result<Participant> Create(dds_domainid_t domain);
  dds_entity_t get() const { return participant_.get(); }

 private:
  Entity participant_;
};

// Nanoseconds for Cyclone's durations.
inline dds_duration_t ToDdsDuration(std::chrono::nanoseconds d) { return d.count(); }

// A writer of one topic type T (the C struct idlc generates).
template <typename T>
class Writer {
 public:
  Writer() = default;
  explicit Writer(Entity writer, std::string topic)
      : writer_(std::move(writer)), topic_(std::move(topic)) {}
  Status Write(const T& sample) const {
    const dds_return_t rc = dds_write(writer_.get(), &sample);
    if (rc < 0) return std::unexpected(DdsError("dds_write(" + topic_ + ")", rc));
    return {};
  }
  // Waits until every matched reliable reader acknowledged what was written.
  Status WaitForAcks(std::chrono::nanoseconds timeout) const {
    const dds_return_t rc = dds_wait_for_acks(writer_.get(), ToDdsDuration(timeout));
    if (rc < 0) return std::unexpected(DdsError("dds_wait_for_acks(" + topic_ + ")", rc));
    return {};
  }
  // Number of readers matched now.
  Result<std::uint32_t> MatchedReaders() const {
    dds_publication_matched_status_t status;
    const dds_return_t rc = dds_get_publication_matched_status(writer_.get(), &status);
    if (rc < 0) return std::unexpected(DdsError("dds_get_publication_matched_status", rc));
    return status.current_count;
  }
  dds_entity_t get() const { return writer_.get(); }

 private:
  Entity writer_;
  std::string topic_;
};

// What a reader delivers besides the sample.
struct SampleMeta {
  bool valid_data = false;  // false: an instance state change only
  dds_instance_state_t instance_state = DDS_IST_ALIVE;
  dds_time_t source_timestamp = 0;
};

// A reader of one topic type T, with a read condition (any sample state) to
// attach to a WaitSet. Take() hands every available sample (at most
// max_samples) to a callback while it is on loan and returns the loan, also
// if the callback throws. Up to kBatch samples come from one dds_take, i.e.
// from one state of the reader's history: with KEEP_LAST 1, at most one per
// instance (a second call could bring the same agent's next revision, taken
// while the callback decoded the first).
template <typename T>
class Reader {
 public:
  Reader() = default;
  Reader(Entity reader, Entity condition, std::string topic)
      : reader_(std::move(reader)), condition_(std::move(condition)), topic_(std::move(topic)) {}
  dds_entity_t condition() const { return condition_.get(); }

  static constexpr int kBatch = 64;

  Result<int> Take(const std::function<void(const T&, const SampleMeta&)>& on_sample,
                   int max_samples = std::numeric_limits<int>::max()) const {
    int total = 0;
    while (total < max_samples) {
      void* samples[kBatch] = {};
      dds_sample_info_t infos[kBatch];
      const int want = std::min(kBatch, max_samples - total);
      const dds_return_t n =
          dds_take(reader_.get(), samples, infos, static_cast<std::size_t>(want),
                   static_cast<std::uint32_t>(want));
      if (n < 0) return std::unexpected(DdsError("dds_take(" + topic_ + ")", n));
      if (n == 0) return total;
      struct Loan {
        dds_entity_t reader;
        void** buf;
        dds_return_t n;
        ~Loan() { (void)dds_return_loan(reader, buf, n); }
      } loan{reader_.get(), samples, n};
      for (dds_return_t i = 0; i < n; ++i) {
        const SampleMeta meta{infos[i].valid_data, infos[i].instance_state,
                              infos[i].source_timestamp};
        on_sample(*static_cast<const T*>(samples[i]), meta);
      }
      total += n;
      if (n < want) return total;
    }
    return total;
  }
  dds_entity_t get() const { return reader_.get(); }

 private:
  Entity reader_;
  Entity condition_;
  std::string topic_;
};

// A waitset with the readers attached and one guard condition to interrupt
// it (for shutdown on a signal).
class WaitSet {
 public:
  static Result<WaitSet> Create(const Participant& participant);
  Status Attach(dds_entity_t entity);
  // Blocks up to timeout; returns the number of triggered entities (0 on
  // timeout).
  Result<int> Wait(std::chrono::nanoseconds timeout) const;
  // Wakes a waiting Wait() (async-signal-unsafe: call from a thread).
  void Wake() const { (void)dds_set_guardcondition(guard_.get(), true); }
  void ClearWake() const { (void)dds_set_guardcondition(guard_.get(), false); }

 private:
  Entity waitset_;
  Entity guard_;  // deleted first, which detaches it
};

// The instances of a reader that missed their requested deadline (QoS
// DEADLINE), as Cyclone's own threads see them: a listener on the reader
// records each miss, however seldom the application takes samples, so a
// reader whose loop was busy through a lapse still learns of it after new
// samples arrived. Create() installs the listener; the destructor removes it
// where the reader is still there. Destroy it after the reader (declare it
// before): deleting the reader ends its callbacks, so none can run on a
// destroyed object.
class DeadlineMisses {
 public:
  static Result<std::unique_ptr<DeadlineMisses>> Create(dds_entity_t reader);
  DeadlineMisses(const DeadlineMisses&) = delete;
  DeadlineMisses& operator=(const DeadlineMisses&) = delete;
  ~DeadlineMisses();

  // The instances that missed a deadline since the last call, each once, in
  // the order of their first miss.
  std::vector<dds_instance_handle_t> Take();

 private:
  explicit DeadlineMisses(dds_entity_t reader) : reader_(reader) {}
  static void OnMissed(dds_entity_t reader, dds_requested_deadline_missed_status_t status,
                       void* self);

  dds_entity_t reader_;
  std::mutex mu_;
  std::vector<dds_instance_handle_t> missed_;  // guarded by mu_
};

}  // namespace fleetmap::dds

#endif  // FLEETMAP_TRANSPORT_DDS_ENTITY_H_

#ifndef FLEETMAP_TRANSPORT_TOPICS_H_
#define FLEETMAP_TRANSPORT_TOPICS_H_

#include <map>
#include <memory>
#include <string>
#include <vector>

#include "idl/fleetmap.h"
#include "transport/dds_entity.h"

// The fleet's topics and their QoS: the one table of docs/dds.md.
namespace fleetmap::dds {

enum class TopicKind {
  kAgentMap,
  kOccupancyMap,
  kGnssReadings,
  kMergedMap,
  kMergedOccupancy,
  kAlignmentReport,
  kAgentStatus
};

template <typename T>
struct TopicTraits;
template <>
struct TopicTraits<fleetmap_dds_AgentMap> {
  static constexpr TopicKind kKind = TopicKind::kAgentMap;
  static constexpr const char* kName = "fleetmap/agent_map";
  static const dds_topic_descriptor_t* Descriptor() { return &fleetmap_dds_AgentMap_desc; }
};
template <>
struct TopicTraits<fleetmap_dds_OccupancyMap> {
  static constexpr TopicKind kKind = TopicKind::kOccupancyMap;
  static constexpr const char* kName = "fleetmap/occupancy_map";
  static const dds_topic_descriptor_t* Descriptor() { return &fleetmap_dds_OccupancyMap_desc; }
};
template <>
struct TopicTraits<fleetmap_dds_GnssReadings> {
  static constexpr TopicKind kKind = TopicKind::kGnssReadings;
  static constexpr const char* kName = "fleetmap/gnss_readings";
  static const dds_topic_descriptor_t* Descriptor() { return &fleetmap_dds_GnssReadings_desc; }
};
template <>
struct TopicTraits<fleetmap_dds_MergedMap> {
  static constexpr TopicKind kKind = TopicKind::kMergedMap;
  static constexpr const char* kName = "fleetmap/merged_map";
  static const dds_topic_descriptor_t* Descriptor() { return &fleetmap_dds_MergedMap_desc; }
};
template <>
struct TopicTraits<fleetmap_dds_MergedOccupancy> {
  static constexpr TopicKind kKind = TopicKind::kMergedOccupancy;
  static constexpr const char* kName = "fleetmap/merged_occupancy";
  static const dds_topic_descriptor_t* Descriptor() { return &fleetmap_dds_MergedOccupancy_desc; }
};
template <>
struct TopicTraits<fleetmap_dds_AlignmentReport> {
  static constexpr TopicKind kKind = TopicKind::kAlignmentReport;
  static constexpr const char* kName = "fleetmap/alignment_report";
  static const dds_topic_descriptor_t* Descriptor() { return &fleetmap_dds_AlignmentReport_desc; }
};
template <>
struct TopicTraits<fleetmap_dds_AgentStatus> {
  static constexpr TopicKind kKind = TopicKind::kAgentStatus;
  static constexpr const char* kName = "fleetmap/agent_status";
  static const dds_topic_descriptor_t* Descriptor() { return &fleetmap_dds_AgentStatus_desc; }
};

// The status heartbeat period of agents; readers declare the agent gone
// after kStatusLease without one (liveliness and deadline).
inline constexpr std::chrono::milliseconds kStatusPeriod{500};
inline constexpr std::chrono::milliseconds kStatusLease{3000};

// QoS of a topic (topic, writer and reader alike):
//   maps, readings and reports: RELIABLE (writes block up to 30 s), TRANSIENT_LOCAL,
//     KEEP_LAST 1 per key, so that a late reader gets every key's latest;
//   status: RELIABLE, VOLATILE, KEEP_LAST 1, liveliness AUTOMATIC and
//     deadline of kStatusLease.
Qos TopicQos(TopicKind kind);

// Readers and writers of the fleet's topics in one partition of one
// participant (tests give every run its own domain id and partition).
class Endpoints {
 public:
  static Result<Endpoints> Create(const Participant& participant, const std::string& partition);

  // Opens out as a writer (reader) of T's topic: one line per endpoint.
  template <typename T>
  Status Open(Writer<T>& out) {
    auto w = MakeWriter<T>();
    if (!w) return std::unexpected(w.error());
    out = std::move(*w);
    return {};
  }
  template <typename T>
  Status Open(Reader<T>& out) {
    auto r = MakeReader<T>();
    if (!r) return std::unexpected(r.error());
    out = std::move(*r);
    return {};
  }

  template <typename T>
  Result<Writer<T>> MakeWriter() {
    auto topic =
        FindTopic(TopicTraits<T>::kKind, TopicTraits<T>::kName, TopicTraits<T>::Descriptor());
    if (!topic) return std::unexpected(topic.error());
    const Qos qos = TopicQos(TopicTraits<T>::kKind);
    auto w = MakeEntity(std::string("dds_create_writer(") + TopicTraits<T>::kName + ")",
                        dds_create_writer(publisher_.get(), *topic, qos.get(), nullptr));
    if (!w) return std::unexpected(w.error());
    return Writer<T>(std::move(*w), TopicTraits<T>::kName);
  }

  template <typename T>
  Result<Reader<T>> MakeReader() {
    auto topic =
        FindTopic(TopicTraits<T>::kKind, TopicTraits<T>::kName, TopicTraits<T>::Descriptor());
    if (!topic) return std::unexpected(topic.error());
    const Qos qos = TopicQos(TopicTraits<T>::kKind);
    auto r = MakeEntity(std::string("dds_create_reader(") + TopicTraits<T>::kName + ")",
                        dds_create_reader(subscriber_.get(), *topic, qos.get(), nullptr));
    if (!r) return std::unexpected(r.error());
    auto c =
        MakeEntity("dds_create_readcondition", dds_create_readcondition(r->get(), DDS_ANY_STATE));
    if (!c) return std::unexpected(c.error());
    return Reader<T>(std::move(*r), std::move(*c), TopicTraits<T>::kName);
  }

 private:
  Result<dds_entity_t> FindTopic(TopicKind kind, const char* name,
                                 const dds_topic_descriptor_t* descriptor);

  dds_entity_t participant_ = 0;
  Entity publisher_;
  Entity subscriber_;
  std::map<TopicKind, Entity> topics_;
};

// What every fleet process opens first: a participant on the domain and the
// endpoints of one partition. Declare it before the readers and writers made
// from it, so that they are destroyed first.
// The agents whose status instance on `reader` missed its deadline since
// the last call (`misses` installed on that reader), in id order, each
// once; an instance already gone is left out. For the merger and the tools
// alike: a lapse that a busy loop would miss by the heartbeats alone.
std::vector<std::string> StatusDeadlineMisses(DeadlineMisses& misses, dds_entity_t reader);

struct Node {
  Participant participant;
  Endpoints endpoints;

  static Result<std::unique_ptr<Node>> Open(std::uint32_t domain, const std::string& partition);
};

}  // namespace fleetmap::dds

#endif  // FLEETMAP_TRANSPORT_TOPICS_H_

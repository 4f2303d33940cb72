#include "transport/topics.h"

#include <set>

#include "transport/convert.h"

namespace fleetmap::dds {

Qos TopicQos(TopicKind kind) {
  Qos qos;
  dds_qset_reliability(qos.get(), DDS_RELIABILITY_RELIABLE, DDS_SECS(30));
  dds_qset_history(qos.get(), DDS_HISTORY_KEEP_LAST, 1);
  if (kind == TopicKind::kAgentStatus) {
    dds_qset_durability(qos.get(), DDS_DURABILITY_VOLATILE);
    dds_qset_liveliness(qos.get(), DDS_LIVELINESS_AUTOMATIC, ToDdsDuration(kStatusLease));
    dds_qset_deadline(qos.get(), ToDdsDuration(kStatusLease));
  } else {
    dds_qset_durability(qos.get(), DDS_DURABILITY_TRANSIENT_LOCAL);
  }
  return qos;
}

Result<Endpoints> Endpoints::Create(const Participant& participant, const std::string& partition) {
  Endpoints e;
  e.participant_ = participant.get();
  Qos qos;
  dds_qset_partition1(qos.get(), partition.c_str());
  auto pub = MakeEntity("dds_create_publisher",
                        dds_create_publisher(participant.get(), qos.get(), nullptr));
  if (!pub) return std::unexpected(pub.error());
  auto sub = MakeEntity("dds_create_subscriber",
                        dds_create_subscriber(participant.get(), qos.get(), nullptr));
  if (!sub) return std::unexpected(sub.error());
  e.publisher_ = std::move(*pub);
  e.subscriber_ = std::move(*sub);
  return e;
}

Result<dds_entity_t> Endpoints::FindTopic(TopicKind kind, const char* name,
                                          const dds_topic_descriptor_t* descriptor) {
  if (auto it = topics_.find(kind); it != topics_.end()) return it->second.get();
  const Qos qos = TopicQos(kind);
  auto t = MakeEntity(std::string("dds_create_topic(") + name + ")",
                      dds_create_topic(participant_, descriptor, name, qos.get(), nullptr));
  if (!t) return std::unexpected(t.error());
  const dds_entity_t handle = t->get();
  topics_.emplace(kind, std::move(*t));
  return handle;
}

std::vector<std::string> StatusDeadlineMisses(DeadlineMisses& misses, dds_entity_t reader) {
  std::set<std::string> ids;
  for (const dds_instance_handle_t instance : misses.Take()) {
    struct Key {
      fleetmap_dds_AgentStatus sample{};
      ~Key() { dds_sample_free(&sample, &fleetmap_dds_AgentStatus_desc, DDS_FREE_CONTENTS); }
    } key;
    if (dds_instance_get_key(reader, instance, &key.sample) != DDS_RETCODE_OK) continue;
    ids.insert(IdlString(key.sample.agent_id));
  }
  return {ids.begin(), ids.end()};
}

Result<std::unique_ptr<Node>> Node::Open(std::uint32_t domain, const std::string& partition) {
  auto node = std::make_unique<Node>();
  auto participant = Participant::Create(domain);
  if (!participant) return std::unexpected(participant.error());
  node->participant = std::move(*participant);
  auto endpoints = Endpoints::Create(node->participant, partition);
  if (!endpoints) return std::unexpected(endpoints.error());
  node->endpoints = std::move(*endpoints);
  return node;
}

}  // namespace fleetmap::dds

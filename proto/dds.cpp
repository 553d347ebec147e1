#include "proto/dds.hpp"

#include <algorithm>
#include <cstdlib>
#include <cstring>
#include <fmt/format.h>

namespace ldrn::proto {

void Entity::reset() {
  if (h_ > 0) dds_delete(h_);
  h_ = 0;
}

std::string dds_error_string(dds_return_t rc) { return fmt::format("{} ({})", dds_strretcode(rc), rc); }

gnss::Result<Participant> Participant::create(uint32_t domain_id, const dds_qos_t* qos) {
  const char* uri = std::getenv("CYCLONEDDS_URI");
  if (!uri || !*uri)
    return gnss::Error{"CYCLONEDDS_URI",
                       "not set: refusing to run Cyclone DDS with its default configuration (it would use the "
                       "external interface); set CYCLONEDDS_URI=file://<repo>/deploy/dds/loopback.xml"};
  if (domain_id > 230) return gnss::Error{"domain_id", fmt::format("{} > 230 gives out-of-range ports", domain_id)};
  const dds_entity_t h = dds_create_participant(domain_id, qos, nullptr);
  if (h < 0) return gnss::Error{"dds_create_participant", dds_error_string(h)};
  Participant p;
  p.e_ = Entity(h);
  p.domain_ = domain_id;
  return p;
}

gnss::Result<Entity> create_topic(const Participant& p, const dds_topic_descriptor_t* desc, const std::string& name) {
  const dds_entity_t t = dds_create_topic(p.handle(), desc, name.c_str(), nullptr, nullptr);
  if (t < 0) return gnss::Error{name, "dds_create_topic: " + dds_error_string(t)};
  return Entity(t);
}

namespace partitions {
std::string station(const std::string& id) { return kStationPrefix + id; }
std::string assist(const std::string& id) { return kAssistPrefix + id; }
}  // namespace partitions

std::string to_string(PartitionCheck c) {
  switch (c) {
    case PartitionCheck::kOwn: return "own";
    case PartitionCheck::kDefault: return "default";
    case PartitionCheck::kOther: return "other";
  }
  return "?";
}

PartitionCheck check_station_partition(const std::vector<std::string>& parts, const std::string& station_id) {
  if (parts.empty() || (parts.size() == 1 && parts[0].empty())) return PartitionCheck::kDefault;
  if (parts.size() == 1 && parts[0] == partitions::station(station_id)) return PartitionCheck::kOwn;
  return PartitionCheck::kOther;
}

namespace {
void set_partitions(dds_qos_t* qos, const Partitions& parts) {
  if (parts.empty()) return;
  std::vector<const char*> names;
  for (const auto& s : parts) names.push_back(s.c_str());
  dds_qset_partition(qos, static_cast<uint32_t>(names.size()), names.data());
}
}  // namespace

std::optional<Partitions> WriterPartitions::of(dds_entity_t reader, dds_instance_handle_t writer) {
  if (auto it = cache_.find(writer); it != cache_.end()) return it->second;
  dds_builtintopic_endpoint_t* ep = dds_get_matched_publication_data(reader, writer);
  if (!ep) return std::nullopt;
  Partitions parts;
  uint32_t n = 0;
  char** names = nullptr;
  if (ep->qos && dds_qget_partition(ep->qos, &n, &names)) {
    for (uint32_t i = 0; i < n; ++i) {
      parts.emplace_back(names[i] ? names[i] : "");
      dds_free(names[i]);
    }
    dds_free(names);
  }
  dds_builtintopic_free_endpoint(ep);
  cache_.emplace(writer, parts);
  return parts;
}

gnss::Result<Entity> create_writer(const Participant& p, dds_entity_t topic, QosProfile q, const Partitions& parts) {
  auto qos = make_qos(q);
  set_partitions(qos.get(), parts);
  const dds_entity_t w = dds_create_writer(p.handle(), topic, qos.get(), nullptr);
  if (w < 0) return gnss::Error{"dds_create_writer", dds_error_string(w)};
  return Entity(w);
}

gnss::Result<Entity> create_reader(const Participant& p, dds_entity_t topic, QosProfile q, const Partitions& parts) {
  auto qos = make_qos(q);
  set_partitions(qos.get(), parts);
  const dds_entity_t r = dds_create_reader(p.handle(), topic, qos.get(), nullptr);
  if (r < 0) return gnss::Error{"dds_create_reader", dds_error_string(r)};
  return Entity(r);
}

int matched_count(dds_entity_t e, bool is_writer) {
  if (is_writer) {
    dds_publication_matched_status_t st{};
    if (dds_get_publication_matched_status(e, &st) < 0) return 0;
    return static_cast<int>(st.current_count);
  }
  dds_subscription_matched_status_t st{};
  if (dds_get_subscription_matched_status(e, &st) < 0) return 0;
  return static_cast<int>(st.current_count);
}

std::vector<ParticipantKey> matched_reader_participants(dds_entity_t writer) {
  std::vector<ParticipantKey> out;
  const int n = matched_count(writer, true);
  if (n <= 0) return out;
  std::vector<dds_instance_handle_t> handles(static_cast<size_t>(n) + 16);  // readers may match meanwhile
  const dds_return_t got = dds_get_matched_subscriptions(writer, handles.data(), handles.size());
  if (got <= 0) return out;
  handles.resize(std::min(handles.size(), static_cast<size_t>(got)));
  for (const auto h : handles) {
    dds_builtintopic_endpoint_t* e = dds_get_matched_subscription_data(writer, h);
    if (!e) continue;  // unmatched since
    ParticipantKey k;
    std::memcpy(k.data(), e->participant_key.v, k.size());
    out.push_back(k);
    dds_builtintopic_free_endpoint(e);
  }
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

int take_raw(dds_entity_t reader, size_t max, const std::function<void(const void*, const dds_sample_info_t&)>& fn) {
  constexpr size_t kBatch = 64;
  void* samples[kBatch];
  dds_sample_info_t infos[kBatch];
  int total = 0;
  while (static_cast<size_t>(total) < max) {
    for (auto& s : samples) s = nullptr;
    const dds_return_t n = dds_take(reader, samples, infos, kBatch, kBatch);
    if (n <= 0) break;
    for (int i = 0; i < n; ++i)
      if (infos[i].valid_data) {
        fn(samples[i], infos[i]);
        ++total;
      }
    dds_return_loan(reader, samples, n);
    if (static_cast<size_t>(n) < kBatch) break;
  }
  return total;
}

gnss::Result<WaitSet> WaitSet::create(const Participant& p) {
  const dds_entity_t ws = dds_create_waitset(p.handle());
  if (ws < 0) return gnss::Error{"dds_create_waitset", dds_error_string(ws)};
  const dds_entity_t g = dds_create_guardcondition(p.handle());
  if (g < 0) return gnss::Error{"dds_create_guardcondition", dds_error_string(g)};
  dds_waitset_attach(ws, g, g);
  return WaitSet(Entity(ws), Entity(g));
}

gnss::Status WaitSet::attach(dds_entity_t reader) {
  const dds_entity_t c = dds_create_readcondition(reader, DDS_ANY_STATE);
  if (c < 0) return gnss::Error{"dds_create_readcondition", dds_error_string(c)};
  const dds_return_t rc = dds_waitset_attach(ws_.handle(), c, reader);
  if (rc < 0) return gnss::Error{"dds_waitset_attach", dds_error_string(rc)};
  conds_.emplace_back(c);
  return {};
}

int WaitSet::wait(std::chrono::milliseconds timeout) {
  const dds_return_t n = dds_waitset_wait(ws_.handle(), nullptr, 0, DDS_MSECS(timeout.count()));
  dds_set_guardcondition(guard_.handle(), false);
  return n;
}

void WaitSet::trigger() { dds_set_guardcondition(guard_.handle(), true); }

int64_t wall_now_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::system_clock::now().time_since_epoch())
      .count();
}

}  // namespace ldrn::proto

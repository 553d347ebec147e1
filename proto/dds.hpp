#pragma once
// Thin RAII wrappers over the Cyclone DDS C API (0.10). Each owns one entity handle and deletes
// it on destruction (deleting a participant deletes its children; wrappers of children must not
// outlive their participant). Errors are gnss::Error values naming the call and the topic.
//
// Safety: Participant::create refuses to start when CYCLONEDDS_URI is not set, because the
// default configuration would pick the machine's external interface (deploy/dds/loopback.xml).
//
// Typed layer: MsgWriter<Msg> / MsgReader<Msg> combine a topic of the IDL type of Msg with the
// validating conversion of proto/convert.hpp: write() rejects invalid domain values, take()
// hands each received sample to a callback as Decoded<Msg> (valid or with its RejectReason).
// A message with several wire versions (ObservationMsg: v1, v2) names the IDL type as the second
// template argument (MsgWriter<ObservationMsg, ldrn_v2_ObservationEpoch>, or the aliases
// ObservationWriterV2 / ObservationReaderV2 / ...V1); the default is MsgTraits<Msg>::Idl.
#include <array>
#include <dds/dds.h>

#include <chrono>
#include <functional>
#include <optional>
#include <string>
#include <unordered_map>
#include <utility>
#include <vector>

#include "common/gnss/result.hpp"
#include "proto/convert.hpp"
#include "proto/qos.hpp"

namespace ldrn::proto {

// Topic names (versioned).
namespace topics {
inline constexpr const char* kStationInfo = "ldrn_v1_station_info";
inline constexpr const char* kObservation = "ldrn_v1_observation";        // station -> server (older stations)
inline constexpr const char* kObservationV2 = "ldrn_v2_observation";      // station -> server
inline constexpr const char* kEphemeris = "ldrn_v1_ephemeris";            // station -> server
inline constexpr const char* kBitStream = "ldrn_v1_bits";                 // station -> server
inline constexpr const char* kHeartbeat = "ldrn_v1_heartbeat";            // every node
inline constexpr const char* kAssistObservation = "ldrn_v1_assist_observation";  // server -> rover (older rovers)
inline constexpr const char* kAssistObservationV2 = "ldrn_v2_assist_observation";  // server -> rover
inline constexpr const char* kAssistEphemeris = "ldrn_v1_assist_ephemeris";
inline constexpr const char* kAssistStationInfo = "ldrn_v1_assist_station_info";
inline constexpr const char* kAssistBitStream = "ldrn_v1_assist_bits";
inline constexpr const char* kSolution = "ldrn_v1_solution";              // rover -> server/anyone
inline constexpr const char* kStationRequest = "ldrn_v1_station_request";  // rover -> server
inline constexpr const char* kStationAssignment = "ldrn_v1_station_assignment";  // server -> rover
}  // namespace topics

// Partitions (DDS Partition QoS; docs/security.md "A station publishes under its own id only").
// A station writes its own topics (StationInfo, observations, ephemerides, bits) in the partition
// "station/<ID>" and nothing else; the server reads those topics in "station/*" and in the
// default partition "" (stations older than the partitions). Under DDS Security each station's
// grant names its partition only (deploy/security/make-pki.sh), so Cyclone's access control
// refuses a writer in another station's partition; the server checks every station sample's id
// against the partition its writer is in (check_station_partition), which holds without security
// too.
// The server republishes each station's observation epochs (ldrn_v2_assist_observation) in the
// partition "assist/<ID>", one writer per station (a rover subscribes only to the stations it may
// use: rover/live; a monitor of every station reads "assist/*"), and a copy in the default
// partition only while a reader there exists (an older rover; status assist_default_copy).
// Every other topic (heartbeats, the v1 assist copy, ephemerides, station infos, bits,
// assignments, rover topics) stays in the default partition.
namespace partitions {
inline constexpr const char* kStationPrefix = "station/";
inline constexpr const char* kAllStations = "station/*";  // a reader's wildcard (fnmatch pattern)
inline constexpr const char* kAssistPrefix = "assist/";
inline constexpr const char* kAllAssist = "assist/*";     // a reader's wildcard: every station's assistance
inline constexpr const char* kDefault = "";               // the default partition
// "station/<id>"; id: a valid identifier (proto/convert.hpp check_id), so never a wildcard.
std::string station(const std::string& id);
// "assist/<id>": the partition of station <id>'s assistance observations (same id rules).
std::string assist(const std::string& id);
}  // namespace partitions

// A station sample against the partitions of the writer it came from.
enum class PartitionCheck {
  kOwn,      // exactly one partition, "station/<station_id>"
  kDefault,  // the default partition only (no partition, or just ""): a station older than the partitions
  kOther     // anything else: another station's partition, several partitions, a wildcard
};
std::string to_string(PartitionCheck c);
PartitionCheck check_station_partition(const std::vector<std::string>& writer_partitions, const std::string& station_id);

class Entity {
 public:
  Entity() = default;
  explicit Entity(dds_entity_t h) : h_(h) {}
  Entity(Entity&& o) noexcept : h_(std::exchange(o.h_, 0)) {}
  Entity& operator=(Entity&& o) noexcept {
    if (this != &o) {
      reset();
      h_ = std::exchange(o.h_, 0);
    }
    return *this;
  }
  Entity(const Entity&) = delete;
  Entity& operator=(const Entity&) = delete;
  ~Entity() { reset(); }
  dds_entity_t handle() const { return h_; }
  void reset();

 private:
  dds_entity_t h_ = 0;
};

std::string dds_error_string(dds_return_t rc);

class Participant {
 public:
  // domain_id 0..230 (each test uses its own). Fails when CYCLONEDDS_URI is unset. qos: e.g.
  // DDS Security properties ("dds.sec.*") for a participant with an identity of its own.
  static gnss::Result<Participant> create(uint32_t domain_id, const dds_qos_t* qos = nullptr);
  dds_entity_t handle() const { return e_.handle(); }
  uint32_t domain_id() const { return domain_; }

 private:
  Entity e_;
  uint32_t domain_ = 0;
};

// Topic of IDL type with descriptor `desc` (one per participant and name).
gnss::Result<Entity> create_topic(const Participant& p, const dds_topic_descriptor_t* desc, const std::string& name);
// The profile's QoS plus a Partition QoS of `parts` (empty: the default partition). A writer or
// reader created on the participant gets an implicit publisher/subscriber of those partitions.
using Partitions = std::vector<std::string>;
gnss::Result<Entity> create_writer(const Participant& p, dds_entity_t topic, QosProfile q, const Partitions& parts = {});
gnss::Result<Entity> create_reader(const Participant& p, dds_entity_t topic, QosProfile q, const Partitions& parts = {});

template <class Msg>
struct MsgTraits;  // the default IDL type of a message
template <class Idl>
struct IdlTraits;  // its descriptor and conversion
#define LDRN_PROTO_IDL(IDL, TO_WIRE)                                             \
  template <>                                                                    \
  struct IdlTraits<IDL> {                                                        \
    static const dds_topic_descriptor_t* desc() { return &IDL##_desc; }          \
    template <class Msg>                                                         \
    static auto to_wire(const Msg& m) { return TO_WIRE(m); }                     \
  };
#define LDRN_PROTO_TRAITS(MSG, IDL) \
  template <>                       \
  struct MsgTraits<MSG> {           \
    using Idl = IDL;                \
  };                                \
  LDRN_PROTO_IDL(IDL, ::ldrn::proto::to_wire)
LDRN_PROTO_TRAITS(StationInfoMsg, ldrn_v1_StationInfo)
LDRN_PROTO_TRAITS(ObservationMsg, ldrn_v1_ObservationEpoch)
LDRN_PROTO_TRAITS(EphemerisMsg, ldrn_v1_Ephemeris)
LDRN_PROTO_TRAITS(BitStreamMsg, ldrn_v1_BitStream)
LDRN_PROTO_TRAITS(SolutionMsg, ldrn_v1_Solution)
LDRN_PROTO_TRAITS(HeartbeatMsg, ldrn_v1_Heartbeat)
LDRN_PROTO_TRAITS(StationRequestMsg, ldrn_v1_StationRequest)
LDRN_PROTO_TRAITS(StationAssignmentMsg, ldrn_v1_StationAssignment)
LDRN_PROTO_IDL(ldrn_v2_ObservationEpoch, ::ldrn::proto::to_wire_v2)
#undef LDRN_PROTO_IDL
#undef LDRN_PROTO_TRAITS

// Number of matched remote endpoints of a writer or reader.
int matched_count(dds_entity_t writer_or_reader, bool is_writer);

// The participants (GUIDs, sorted, unique) of the readers matched with a writer, from Cyclone's
// DCPSSubscription data: tells whether a node that reads one topic version also reads another.
using ParticipantKey = std::array<uint8_t, 16>;
std::vector<ParticipantKey> matched_reader_participants(dds_entity_t writer);

template <class Msg, class Idl = typename MsgTraits<Msg>::Idl>
class MsgWriter {
 public:
  static gnss::Result<MsgWriter> create(const Participant& p, const std::string& topic, QosProfile q,
                                        const Partitions& parts = {}) {
    auto t = create_topic(p, IdlTraits<Idl>::desc(), topic);
    if (!t) return t.error();
    auto w = create_writer(p, t->handle(), q, parts);
    if (!w) return w.error();
    return MsgWriter(std::move(*t), std::move(*w), topic);
  }
  // Validates, converts and writes. Errors: invalid message (the conversion's Error) or a DDS
  // failure (e.g. timeout of a blocked KEEP_ALL writer).
  gnss::Status write(const Msg& m) {
    auto w = IdlTraits<Idl>::to_wire(m);
    if (!w) return w.error();
    const dds_return_t rc = dds_write(writer_.handle(), w->get());
    if (rc < 0) return gnss::Error{topic_, "dds_write: " + dds_error_string(rc)};
    return {};
  }
  int matched() const { return matched_count(writer_.handle(), true); }
  // Blocks until at least n readers matched or the timeout passes; returns the final count.
  int wait_matched(int n, std::chrono::milliseconds timeout) const;
  dds_entity_t handle() const { return writer_.handle(); }

 private:
  MsgWriter(Entity t, Entity w, std::string name) : topic_ent_(std::move(t)), writer_(std::move(w)), topic_(std::move(name)) {}
  Entity topic_ent_, writer_;
  std::string topic_;
};

// take_raw: loans up to max samples of IDL type and calls fn(const void* sample, info) for each.
int take_raw(dds_entity_t reader, size_t max, const std::function<void(const void*, const dds_sample_info_t&)>& fn);

template <class Msg, class Idl = typename MsgTraits<Msg>::Idl>
class MsgReader {
 public:
  static gnss::Result<MsgReader> create(const Participant& p, const std::string& topic, QosProfile q,
                                        const Partitions& parts = {}) {
    auto t = create_topic(p, IdlTraits<Idl>::desc(), topic);
    if (!t) return t.error();
    auto r = create_reader(p, t->handle(), q, parts);
    if (!r) return r.error();
    return MsgReader(std::move(*t), std::move(*r));
  }
  // Takes every available sample (valid data only) and calls fn(Decoded<Msg>&&). Returns the count.
  template <class Fn>
  int take(Fn&& fn, size_t max = 256) {
    return take_raw(reader_.handle(), max, [&](const void* s, const dds_sample_info_t&) {
      fn(from_wire(*static_cast<const Idl*>(s)));
    });
  }
  // Same, with the sample's source timestamp (ns since the UNIX epoch, the writer's clock):
  // fn(Decoded<Msg>&&, int64_t source_unix_ns).
  template <class Fn>
  int take_stamped(Fn&& fn, size_t max = 256) {
    return take_raw(reader_.handle(), max, [&](const void* s, const dds_sample_info_t& info) {
      fn(from_wire(*static_cast<const Idl*>(s)), static_cast<int64_t>(info.source_timestamp));
    });
  }
  // Same, with the instance handle of the remote writer the sample came from
  // (dds_sample_info_t::publication_handle; WriterPartitions looks up its partitions):
  // fn(Decoded<Msg>&&, dds_instance_handle_t writer).
  template <class Fn>
  int take_from(Fn&& fn, size_t max = 256) {
    return take_raw(reader_.handle(), max, [&](const void* s, const dds_sample_info_t& info) {
      fn(from_wire(*static_cast<const Idl*>(s)), info.publication_handle);
    });
  }
  // Same, with the raw IDL sample (for tests of the validation path).
  template <class Fn>
  int take_idl(Fn&& fn, size_t max = 256) {
    return take_raw(reader_.handle(), max, [&](const void* s, const dds_sample_info_t&) {
      fn(*static_cast<const Idl*>(s));
    });
  }
  int matched() const { return matched_count(reader_.handle(), false); }
  dds_entity_t handle() const { return reader_.handle(); }

 private:
  MsgReader(Entity t, Entity r) : topic_ent_(std::move(t)), reader_(std::move(r)) {}
  Entity topic_ent_, reader_;
};

// The partitions of the remote writers a reader matched, by publication handle (what a received
// sample's info names). Looked up in Cyclone's matched-publication data (the writer's QoS as
// discovered; under DDS Security discovery is authenticated and the partitions were checked
// against the writer's grant) on a writer's first sample and cached. nullopt: the reader does not
// (or no longer) know the writer -- its samples cannot be attributed and are to be refused.
class WriterPartitions {
 public:
  std::optional<Partitions> of(dds_entity_t reader, dds_instance_handle_t writer);

 private:
  std::unordered_map<dds_instance_handle_t, Partitions> cache_;
};

// Writer of raw IDL samples (tests and benchmarks inject malformed samples with it).
template <class Idl>
gnss::Status write_idl(dds_entity_t writer, const Idl& s) {
  const dds_return_t rc = dds_write(writer, &s);
  if (rc < 0) return gnss::Error{"dds_write", dds_error_string(rc)};
  return {};
}

// Wait set over readers: wait() returns when any attached reader has data or the timeout passes.
class WaitSet {
 public:
  static gnss::Result<WaitSet> create(const Participant& p);
  gnss::Status attach(dds_entity_t reader);
  // Number of triggered conditions (0 on timeout), or a negative DDS return code.
  int wait(std::chrono::milliseconds timeout);
  // Wakes a wait() from another thread (or a signal handler).
  void trigger();

 private:
  explicit WaitSet(Entity ws, Entity guard) : ws_(std::move(ws)), guard_(std::move(guard)) {}
  Entity ws_, guard_;
  std::vector<Entity> conds_;
};

template <class Msg, class Idl>
int MsgWriter<Msg, Idl>::wait_matched(int n, std::chrono::milliseconds timeout) const {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  int m = matched();
  while (m < n && std::chrono::steady_clock::now() < deadline) {
    dds_sleepfor(DDS_MSECS(10));
    m = matched();
  }
  return m;
}

using ObservationWriterV1 = MsgWriter<ObservationMsg, ldrn_v1_ObservationEpoch>;
using ObservationReaderV1 = MsgReader<ObservationMsg, ldrn_v1_ObservationEpoch>;
using ObservationWriterV2 = MsgWriter<ObservationMsg, ldrn_v2_ObservationEpoch>;
using ObservationReaderV2 = MsgReader<ObservationMsg, ldrn_v2_ObservationEpoch>;

// CLOCK_REALTIME in ns (publish timestamps for latency measurement).
int64_t wall_now_ns();

}  // namespace ldrn::proto

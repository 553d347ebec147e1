#pragma once
// Named QoS profiles of the LDRN topics.
//
//   kArchive   reliable, KEEP_ALL, volatile, max_blocking_time 2 s. Station -> server data
//              that must be archived completely. KEEP_LAST would be a trap here: under
//              overload Cyclone overwrites unacknowledged samples while dds_write returns OK
//              (see ../shared/notes/cyclonedds.md); KEEP_ALL makes the writer block instead,
//              and dds_write fails with a timeout after max_blocking_time (reported, counted).
//   kAssist    reliable, KEEP_LAST 64 per instance, volatile. Server -> rover observations and
//              bits: a rover that falls behind loses old epochs (it checks sequence numbers),
//              the server never blocks on a slow rover.
//   kState     reliable, KEEP_LAST 1 per instance, transient-local. Latest value per key
//              (StationInfo, Ephemeris, StationAssignment): late joiners get the current state.
//   kEvent     reliable, KEEP_LAST 16, volatile (Solution, StationRequest).
//   kHeartbeat best effort, KEEP_LAST 1, volatile, liveliness automatic.
#include <dds/dds.h>

#include <memory>
#include <string>

namespace ldrn::proto {

enum class QosProfile { kArchive, kAssist, kState, kEvent, kHeartbeat };
std::string to_string(QosProfile p);

struct QosDeleter {
  void operator()(dds_qos_t* q) const { dds_delete_qos(q); }
};
using QosPtr = std::unique_ptr<dds_qos_t, QosDeleter>;

// Reader and writer QoS of a profile (the same policies; readers get the matching history).
QosPtr make_qos(QosProfile p);

}  // namespace ldrn::proto

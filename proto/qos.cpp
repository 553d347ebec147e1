#include "proto/qos.hpp"

namespace ldrn::proto {

std::string to_string(QosProfile p) {
  switch (p) {
    case QosProfile::kArchive: return "archive";
    case QosProfile::kAssist: return "assist";
    case QosProfile::kState: return "state";
    case QosProfile::kEvent: return "event";
    case QosProfile::kHeartbeat: return "heartbeat";
  }
  return "?";
}

QosPtr make_qos(QosProfile p) {
  QosPtr q(dds_create_qos());
  switch (p) {
    case QosProfile::kArchive:
      dds_qset_reliability(q.get(), DDS_RELIABILITY_RELIABLE, DDS_SECS(2));
      dds_qset_history(q.get(), DDS_HISTORY_KEEP_ALL, 0);
      dds_qset_durability(q.get(), DDS_DURABILITY_VOLATILE);
      break;
    case QosProfile::kAssist:
      dds_qset_reliability(q.get(), DDS_RELIABILITY_RELIABLE, DDS_MSECS(100));
      dds_qset_history(q.get(), DDS_HISTORY_KEEP_LAST, 64);
      dds_qset_durability(q.get(), DDS_DURABILITY_VOLATILE);
      break;
    case QosProfile::kState:
      dds_qset_reliability(q.get(), DDS_RELIABILITY_RELIABLE, DDS_MSECS(100));
      dds_qset_history(q.get(), DDS_HISTORY_KEEP_LAST, 1);
      dds_qset_durability(q.get(), DDS_DURABILITY_TRANSIENT_LOCAL);
      break;
    case QosProfile::kEvent:
      dds_qset_reliability(q.get(), DDS_RELIABILITY_RELIABLE, DDS_MSECS(100));
      dds_qset_history(q.get(), DDS_HISTORY_KEEP_LAST, 16);
      dds_qset_durability(q.get(), DDS_DURABILITY_VOLATILE);
      break;
    case QosProfile::kHeartbeat:
      dds_qset_reliability(q.get(), DDS_RELIABILITY_BEST_EFFORT, 0);
      dds_qset_history(q.get(), DDS_HISTORY_KEEP_LAST, 1);
      dds_qset_durability(q.get(), DDS_DURABILITY_VOLATILE);
      break;
  }
  return q;
}

}  // namespace ldrn::proto

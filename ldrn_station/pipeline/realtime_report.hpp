#pragma once
// The station's strict-real-time figures in words, for its heartbeat (proto::HeartbeatMsg::detail,
// at most 127 characters on the wire) and its end-of-run summary (source::RealtimeStatus, from a
// paced receiver source: ldrn_station/frontend/receiver_source.hpp).
//
//   realtime_detail:  "rt: lat 2.1/5.3/9.8 ms, x6.2, ovr 0, shed 12s 0ch"
//                      latency p50/p99/max from an epoch's last sample to its publication (ms),
//                      processing real-time factor, source overruns, search rounds and channels
//                      shed; ", cap N" / ", paused" while a channel cap / a search pause holds;
//                      "-" for a figure not measured yet. At most 80 characters.
//   realtime_degraded: the heartbeat's health drops to degraded while channels are capped or
//                      when overruns happened since the previous heartbeat.
#include <cstdint>
#include <string>

#include "common/source/observation_source.hpp"

namespace ldrn::station {

std::string realtime_detail(const source::RealtimeStatus& s);
bool realtime_degraded(const source::RealtimeStatus& s, int64_t overruns_at_last_heartbeat);

}  // namespace ldrn::station

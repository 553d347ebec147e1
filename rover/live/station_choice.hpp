#pragma once
// Which station the live rover differences against, when the server's ranked candidate list
// (StationAssignmentMsg, nearest first, live stations only) names a nearer one than the current.
//
// At start-up the stations come on line one by one: the first assignment may list only the first
// station that published (on a receiver network its epochs start within a few ms of each other,
// and the rover asks every 100 ms), which can be a distant one. Staying on it costs the whole run
// (a 22 km baseline where a 1.8 km one was available: issue 8, the receiver-station demo). A
// switch costs an ambiguity reset, so the rover moves only to a station markedly nearer:
//   switch to the front candidate c when c is not the current station, c is alive (its
//   observations arrive), and d(c) < nearer_switch_ratio · d(current),
// d from the candidate list. nearer_switch_ratio = 0 never switches for distance (only on
// silence). The current station missing from the list (silent at the server) is the silence
// path's business, not this one's.
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "proto/messages.hpp"

namespace ldrn::rover {

std::optional<std::string> nearer_station(const std::string& current,
                                          const std::vector<proto::StationCandidateMsg>& candidates,
                                          const std::function<bool(const std::string&)>& alive,
                                          double nearer_switch_ratio);

}  // namespace ldrn::rover

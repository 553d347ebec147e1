#pragma once
// Which station the live rover differences against.
//
// The server answers each StationRequest with a ranked candidate list (StationAssignmentMsg,
// nearest first), but only of the stations live *at the server at that moment*: on a loaded
// machine, or paced below real time (a station's epochs then come 0.2 / speed s of wall time
// apart), a near station can be missing from one list and back in the next. The rover therefore
// keeps its own table: every station's latest distance from any list (StationDistances), and
// judges liveness itself (its own feed of each station's observations).
//
// At start-up the stations come on line one by one: the first assignment may list only the first
// station that published (on a receiver network its epochs start within a few ms of each other,
// and the rover asks every 100 ms), which can be a distant one. Staying on it costs the whole run
// (a 22 km baseline where a 1.8 km one was available: issue 8, the receiver-station demo). A
// switch costs an ambiguity reset, so the rover moves only to a station markedly nearer.
//
// The rule (choose_station), with d the table's distances and "live" the rover's own test (the
// station's observations arrived within [live] station_silent_s of wall time):
//   n = the nearest live station other than the current one;
//   the current station silent        -> n, but only if n has data the current one lacks (its
//                                        newest epoch is later than the current's newest: when
//                                        every station lags alike, as under load, switching gains
//                                        nothing and costs a reset);
//   the current station live           -> n when d(n) < nearer_switch_ratio · d(current)
//                                        (nearer_switch_ratio = 0: never for distance);
//   otherwise stay.
// A silent station thus gives way to the nearest live one, never to a far one while a nearer one
// is live — whatever the last list held (a load run of the urban demo switched from MAST, 2.5 km,
// to NW06, 11.9 km, and fixed wrongly there: docs/binaries/network.md).
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "common/gnss/time.hpp"
#include "proto/messages.hpp"

namespace ldrn::rover {

// Each station's latest distance from the rover (m), as the server's lists gave it; a station
// absent from a later list keeps its last distance.
class StationDistances {
 public:
  void update(const std::vector<proto::StationCandidateMsg>& candidates);
  std::optional<double> distance_m(const std::string& id) const;
  const std::map<std::string, double>& all() const { return d_; }

 private:
  std::map<std::string, double> d_;
};

// What the rover knows of a station's feed at the moment of the choice.
struct StationFeedState {
  bool live = false;                         // observations arrived within station_silent_s (wall)
  std::optional<gnss::GpsTime> newest_epoch;  // the newest epoch received from it
};

enum class SwitchReason { kNearer, kSilent };

struct StationSwitch {
  std::string station;
  SwitchReason reason;
};

// The rule above. `feed(id)` describes a station's feed; `current` non-empty.
std::optional<StationSwitch> choose_station(const std::string& current, const StationDistances& distances,
                                            const std::function<StationFeedState(const std::string&)>& feed,
                                            double nearer_switch_ratio);

}  // namespace ldrn::rover

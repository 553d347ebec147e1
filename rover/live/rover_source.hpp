#pragma once
// Where the live rover's own observations come from: the observation-source seam shared with the
// station (common/source/observation_source.hpp) plus what only a rover does with its source.
// Two implementations: RINEX replay (rinex_rover_source.hpp) and the rover's software receiver
// on IF (receiver_rover_source.hpp).
//
//   add_assistance(nav): the ephemerides (and ionosphere) the network sent so far (the server's
//                        assistance topic, rover_live.cpp): a receiver searches with them
//                        (assisted acquisition, Receiver::add_assistance). Called whenever a new
//                        ephemeris arrived, between next() calls or from inside next() (the
//                        poll hook).
//   set_wipeoff_source(w): the network's navigation symbols, for the receiver's data wipeoff
//                        (common/sdr/receiver/wipeoff_source.hpp); w outlives the source.
//   set_poll_hook(f):    a source that runs for a long time inside next() (a receiver warming
//                        up, reading a pipe) calls f every few tens of ms of wall time there, so
//                        the rover keeps receiving the network (assistance, heartbeats) meanwhile.
//   finish():            the run ended: write what the source keeps until then (the receiver's
//                        RINEX observation file). Errors name the file.
//   epoch_played(t, due): the rover plays the epoch at t (one next() gave) now; it was due at
//                        `due` on the rover's clock. Then base_waited(t, w): it waited w (wall)
//                        for the base epoch of t ([live] base_wait_ms at most); then
//                        epoch_published(t) once its Solution is written (a receiver measures the
//                        latency between the two, with and without the base wait).
//   clock():             a source paced on the network's clock (--start with --sync-wall or
//                        --sync-wall-file): that clock, once known; the rover plays its epochs on
//                        it.
// Single-threaded: every call, and the hooks, on the rover's one thread.
#include <chrono>
#include <functional>
#include <optional>

#include "common/gnss/replay_clock.hpp"
#include "common/nav/nav_store.hpp"
#include "common/sdr/receiver/wipeoff_source.hpp"
#include "common/source/observation_source.hpp"

namespace ldrn::rover {

class RoverSource : public source::ObservationSource {
 public:
  virtual void add_assistance(const nav::NavStore&) {}
  virtual void set_wipeoff_source(const sdr::WipeoffSymbolSource*) {}
  virtual void set_poll_hook(std::function<void()>) {}
  virtual gnss::Status finish() { return {}; }
  virtual void epoch_played(const gnss::GpsTime& /*t*/, std::chrono::system_clock::time_point /*due*/) {}
  virtual void base_waited(const gnss::GpsTime& /*t*/, std::chrono::nanoseconds /*wait*/) {}
  virtual std::optional<gnss::ReplayClock> clock() const { return std::nullopt; }
};

}  // namespace ldrn::rover

#pragma once
// A station's stream pushed to one NTRIP caster mountpoint: common/rtcm/stream.hpp's
// StreamEncoder (the same frames the server's caster sends for a DDS station: MSM4/MSM7, 1006,
// 1033, 1019/1045/1046 at StreamRates in data time) over an NtripPushClient (ntrip_push.hpp).
// Called from the station node's thread: on_station() when the StationInfo is (re)published,
// on_ephemeris() for each ephemeris the station has (kept in a NavStore: a RINEX replay hands
// over a whole day at once), on_epoch() for every published epoch: for each satellite of the
// epoch the record NavStore::select() picks at the epoch's time is the current one -- a new
// current record is sent at once and joins the header a reconnection sends first -- then the
// frames due (the encoder runs on the caller's thread, the socket on the client's). Never blocks.
#include <memory>

#include "common/gnss/observation.hpp"
#include "common/nav/ephemeris.hpp"
#include "common/nav/nav_store.hpp"
#include "common/rtcm/stream.hpp"
#include "ldrn_station/config/station_config.hpp"
#include "ldrn_station/push/ntrip_push.hpp"

namespace ldrn::station {

struct RtcmPushOptions {
  NtripPushOptions caster;
  rtcm::StreamOptions stream;
};

// From a [[ntrip_push]] table (station_config.hpp).
RtcmPushOptions rtcm_push_options(const NtripPushConfig& c);

class RtcmPush {
 public:
  explicit RtcmPush(RtcmPushOptions o);
  gnss::Status start() { return client_.start(); }
  void stop() { client_.stop(); }
  void on_station(rtcm::StreamStation s);
  void on_ephemeris(const nav::Ephemeris& e);
  void on_epoch(const gnss::ObsEpoch& e);
  const rtcm::StreamStats& stream_stats() const { return enc_.stats(); }
  uint64_t ephemeris_errors() const { return eph_errors_; }
  const NtripPushStats& push_stats() const { return client_.stats(); }
  std::string last_error() const { return client_.last_error(); }
  const RtcmPushOptions& options() const { return opt_; }

 private:
  RtcmPushOptions opt_;
  rtcm::StreamEncoder enc_;
  nav::NavStore store_;
  rtcm::EphemerisFrames eph_;
  uint64_t eph_errors_ = 0;
  bool have_station_ = false;
  NtripPushClient client_;
};

}  // namespace ldrn::station

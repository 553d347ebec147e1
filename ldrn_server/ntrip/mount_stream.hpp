#pragma once
// What a station's mountpoint sends, pure (no sockets): the station's RTCM 3.3 stream built by
// common/rtcm/stream.hpp's StreamEncoder (the same encoder ldrn_station pushes to casters with)
// from what the server receives over DDS (or from an upload), MSM7 at the rates of StreamRates
// in data time; plus the mountpoint's sourcetable record. Failure modes: stream.hpp's.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "common/gnss/observation.hpp"
#include "common/nav/ephemeris.hpp"
#include "common/rtcm/stream.hpp"
#include "ldrn_server/ntrip/protocol.hpp"

namespace ldrn::server::ntrip {

using rtcm::append_frame;
using rtcm::EphemerisFrames;
using rtcm::StreamRates;
using MountStreamStats = rtcm::StreamStats;

struct StationDescription {
  std::string mountpoint;
  std::string name;
  gnss::Vec3 arp_ecef_m{0, 0, 0};
  std::string antenna_type, receiver_type;
  std::vector<gnss::Signal> signals;  // to describe the stream (systems, carriers)
};

class MountStream {
 public:
  MountStream(StationDescription d, uint16_t rtcm_station_id, StreamRates rates);
  void set_description(StationDescription d);
  const StationDescription& description() const { return desc_; }
  uint16_t rtcm_station_id() const { return enc_.options().station_id; }

  // Frames due with this epoch (station messages first, then MSM), empty when none are due.
  std::vector<uint8_t> on_epoch(const gnss::ObsEpoch& e, const EphemerisFrames& eph) { return enc_.on_epoch(e, eph); }
  // Frames a new client receives before the live stream: 1006, 1033, every current ephemeris.
  std::vector<uint8_t> header(const EphemerisFrames& eph) const { return enc_.header(eph); }
  // The sourcetable record (authentication and the bitrate measured so far).
  StrRecord str_record(char authentication) const;
  // "1006(10),1033(30),1077(1),1097(1),1019(60),1046(60)" for the systems of the signals.
  std::string format_details() const { return enc_.format_details(); }
  const MountStreamStats& stats() const { return enc_.stats(); }

 private:
  StationDescription desc_;
  rtcm::StreamEncoder enc_;
};

}  // namespace ldrn::server::ntrip

#pragma once
// A station's RTCM 3.3 stream, pure (no sockets): the frames a station sends, built from its
// observation epochs and the network's ephemerides at the rates of StreamRates in data time.
// Shared by the server's caster mountpoints (ldrn_server/ntrip/mount_stream.hpp) and the
// station's push to a caster (ldrn_station/push/rtcm_push.hpp), so both send the same stream.
//
//   MSM7 (1077 GPS, 1097 Galileo, 1107 SBAS)  every msm_interval_s (0 = every epoch);
//     or MSM4 (1074, 1094, 1104) with StreamOptions::msm = Msm4
//   1006 (ARP + antenna height 0)             every arp_interval_s
//   1033 (antenna and receiver descriptors)   every descriptor_interval_s
//   1019 / 1045 / 1046 ephemerides            every ephemeris_interval_s: the latest record of
//                                              each satellite; a new record (another IOD) at once
//                                              (EphemerisFrames; no GLONASS 1020: the network
//                                              carries no GLONASS ephemerides)
// Periods are due on data time (the epochs' GPST), so a replay at 10x sends them 10x as often
// in wall time, as a live station would if it were 10x as fast. The station and descriptor
// frames and every current ephemeris are also the "header" a new client (or a reconnected
// push) receives first: a rover needs the base position before it can use an MSM.
// Failure modes: an epoch the MSM encoder refuses (time not a whole millisecond) is counted and
// skipped; an ephemeris outside its message's fields is an error of EphemerisFrames::update.
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "common/gnss/frames.hpp"
#include "common/gnss/ids.hpp"
#include "common/gnss/observation.hpp"
#include "common/nav/ephemeris.hpp"
#include "common/rtcm/msm_obs.hpp"

namespace ldrn::rtcm {

struct StreamRates {
  double msm_interval_s = 1.0;          // 0 = every epoch
  double arp_interval_s = 10.0;         // 1006
  double descriptor_interval_s = 30.0;  // 1033
  double ephemeris_interval_s = 60.0;   // 1019, 1045, 1046
};

struct StreamOptions {
  uint16_t station_id = 0;  // DF003, 0..4095
  MsmType msm = MsmType::Msm7;
  StreamRates rates;
};

// What the station frames describe.
struct StreamStation {
  gnss::Vec3 arp_ecef_m{0, 0, 0};
  std::string antenna_type, receiver_type;  // truncated to kMaxDescriptorChars
  std::vector<gnss::Signal> signals;        // the systems of the stream (1006 flags, format details)
};

struct StreamStats {
  uint64_t epochs_in = 0, epochs_sent = 0, frames = 0, bytes = 0;
  uint64_t encode_errors = 0, ephemeris_errors = 0;
  std::optional<gnss::GpsTime> first_time, last_time;  // data time of the first and last epoch sent
};

// Latest ephemeris frame per satellite (and message), e.g. the network's ephemerides.
class EphemerisFrames {
 public:
  // The frame of e if it is a new record for its satellite (another IOD or toe), else nothing
  // (also for systems without an RTCM 3.3 ephemeris message here: SBAS, GLONASS, ...).
  // Error: the record does not fit its message (e.g. a GPS week before 1980).
  gnss::Result<std::optional<std::vector<uint8_t>>> update(const nav::Ephemeris& e);
  // Every current frame (satellite order).
  std::vector<uint8_t> all() const;
  std::size_t size() const { return frames_.size(); }

 private:
  struct Entry {
    int iod = -1;
    double toe_s = 0;
    std::vector<uint8_t> frame;
  };
  std::map<std::pair<gnss::SatId, int>, Entry> frames_;  // (satellite, message number)
};

class StreamEncoder {
 public:
  StreamEncoder(StreamStation s, StreamOptions o);
  void set_station(StreamStation s) { station_ = std::move(s); }
  const StreamStation& station() const { return station_; }
  const StreamOptions& options() const { return opt_; }

  // Frames due with this epoch (station messages first, then MSM, then ephemerides), empty
  // when none are due.
  std::vector<uint8_t> on_epoch(const gnss::ObsEpoch& e, const EphemerisFrames& eph);
  // Frames a new client receives before the live stream: 1006, 1033, every current ephemeris.
  std::vector<uint8_t> header(const EphemerisFrames& eph) const;
  // "1006(10),1033(30),1077(1),1097(1),1019(60),1046(60)": message(period s) for the systems
  // of the signals (a sourcetable STR record's format details).
  std::string format_details() const;
  const StreamStats& stats() const { return stats_; }

 private:
  std::vector<uint8_t> station_frames(bool arp, bool descriptor) const;
  StreamStation station_;
  StreamOptions opt_;
  MsmEncoder enc_;
  std::optional<gnss::GpsTime> last_msm_, last_arp_, last_desc_, last_eph_;
  StreamStats stats_;
};

// A frame around a payload (the payload must be <= 1023 bytes, else nothing), appended to out.
void append_frame(std::vector<uint8_t>& out, const std::vector<uint8_t>& payload);

}  // namespace ldrn::rtcm

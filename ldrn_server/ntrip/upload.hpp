#pragma once
// A station upload (v1 SOURCE / v2 POST), pure: bytes in, decoded station data out, with our
// own deframer and decoders (common/rtcm) -- a third-party frame is never relayed as received:
// the caster re-encodes what decoded, so a frame that does not decode cannot reach a client.
//
// Accepted: MSM4/MSM7 of every system (epochs, common/rtcm/msm_obs.hpp), 1005/1006 (position),
// 1033 (descriptors), 1019/1045/1046 (ephemerides). Other message numbers (1007/1008, 1230,
// SSR, ...) are counted and dropped.
// Fatal (the connection is closed, nothing of it archived after the error):
//  * a frame with a bad CRC, or bytes between frames after the first good frame (TCP does not
//    corrupt bytes: this is not RTCM 3);
//  * more than max_leading_garbage_bytes before the first frame;
//  * a CRC-valid frame of an accepted message that does not decode, or a station ID (DF003)
//    other than the stream's first one.
// Decoding times need a reference (MSM carries only the time of week, 1019 a 10-bit week,
// 1045/1046 a 12-bit week): the caller passes the network time (or the wall clock as GPST).
// The week ambiguity: until the stream's first epoch has decoded, messages are resolved within
// half a week of the caller's reference; after it, near the stream's own latest epoch, so one
// upload is never split across weeks by a reference that moves under it (a replaying network
// looping back, the wall clock taking over from the network time) and crosses a week rollover as
// its data does. What stays ambiguous: a stream whose first epoch lies more than half a week from
// the reference is placed whole weeks off. With a network time the node's time check
// (max_time_offset_s) then refuses its epochs; with none yet (no DDS station), the reference is
// the wall clock, and a replay of data older than half a week would be archived weeks off.
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "common/gnss/observation.hpp"
#include "common/gnss/result.hpp"
#include "common/nav/ephemeris.hpp"
#include "common/rtcm/frame.hpp"
#include "common/rtcm/msm_obs.hpp"
#include "common/rtcm/station.hpp"

namespace ldrn::server::ntrip {

struct UploadOptions {
  std::size_t max_leading_garbage_bytes = 4096;
};

struct UploadOutput {
  std::vector<gnss::ObsEpoch> epochs;
  std::optional<rtcm::StationPosition> position;     // the latest 1005/1006 of this chunk
  std::optional<rtcm::StationDescriptors> descriptors;
  std::vector<nav::Ephemeris> ephemerides;
};

struct UploadStats {
  uint64_t bytes = 0, frames = 0, epochs = 0, ephemerides = 0, ignored_messages = 0;
};

class UploadDecoder {
 public:
  explicit UploadDecoder(std::string mountpoint, UploadOptions o = {});
  // Decodes what `bytes` completes. Error (fatal, see above) names the mountpoint, the frame
  // number and the message.
  gnss::Result<UploadOutput> push(std::span<const uint8_t> bytes, const gnss::GpsTime& reference);
  // The epoch still pending at the end of the stream.
  std::optional<gnss::ObsEpoch> flush() { return msm_.flush(); }
  const UploadStats& stats() const { return stats_; }

 private:
  std::string mount_;
  UploadOptions opt_;
  rtcm::Deframer deframer_;
  rtcm::MsmDecoder msm_;
  std::optional<uint16_t> station_id_;
  std::optional<gnss::GpsTime> stream_time_;  // the latest epoch decoded: the reference after the first
  gnss::Status after_first_frame() const;
  std::size_t first_discarded_ = 0, first_crc_failures_ = 0;  // garbage before the first frame
  UploadStats stats_;
};

}  // namespace ldrn::server::ntrip

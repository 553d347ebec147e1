#include "ldrn_server/ntrip/upload.hpp"

#include <fmt/format.h>

#include "common/rtcm/bits.hpp"
#include "common/rtcm/ephemeris.hpp"

namespace ldrn::server::ntrip {

UploadDecoder::UploadDecoder(std::string mountpoint, UploadOptions o) : mount_(std::move(mountpoint)), opt_(o) {}

gnss::Status UploadDecoder::after_first_frame() const {
  const auto& d = deframer_.diagnostics();
  const std::string w = fmt::format("upload {}:after frame {}", mount_, stats_.frames);
  if (d.crc_failures > first_crc_failures_) return gnss::Error{w, "CRC-24Q mismatch: not an RTCM 3 stream"};
  if (d.bytes_discarded > first_discarded_)
    return gnss::Error{w, fmt::format("{} bytes between frames: not an RTCM 3 stream", d.bytes_discarded - first_discarded_)};
  return {};
}

gnss::Result<UploadOutput> UploadDecoder::push(std::span<const uint8_t> bytes, const gnss::GpsTime& reference) {
  UploadOutput out;
  stats_.bytes += bytes.size();
  deframer_.push(bytes);
  auto where = [&](uint64_t frame, int msg) {
    return msg ? fmt::format("upload {}:frame {}:message {}", mount_, frame, msg)
               : fmt::format("upload {}:frame {}", mount_, frame);
  };
  auto check_station = [&](uint16_t id, int msg) -> gnss::Status {
    if (!station_id_) station_id_ = id;
    if (*station_id_ != id)
      return gnss::Error{where(stats_.frames, msg), fmt::format("station ID {} in a stream of station {}", id, *station_id_)};
    return {};
  };
  // The week: the caller's reference until the stream's first epoch, then the stream's own time.
  auto ref = [&] { return stream_time_ ? *stream_time_ : reference; };
  while (auto payload = deframer_.next()) {
    ++stats_.frames;
    const auto& d = deframer_.diagnostics();
    if (stats_.frames == 1) {
      if (d.bytes_discarded > opt_.max_leading_garbage_bytes)
        return gnss::Error{where(1, 0), fmt::format("{} bytes before the first frame: not an RTCM 3 stream", d.bytes_discarded)};
      first_discarded_ = d.bytes_discarded;
      first_crc_failures_ = d.crc_failures;
    }
    if (auto s = after_first_frame(); !s) return s.error();
    auto num = rtcm::message_number(*payload);
    if (!num) return gnss::Error{where(stats_.frames, 0), num.error().message()};
    const int n = *num;
    if (rtcm::msm_kind(static_cast<uint16_t>(n))) {
      auto m = rtcm::decode_msm(*payload);
      if (!m) return gnss::Error{where(stats_.frames, n), m.error().message()};
      if (auto s = check_station(m->header.station_id, n); !s) return s.error();
      for (auto& e : msm_.push(*m, ref())) {
        ++stats_.epochs;
        if (!stream_time_ || e.time > *stream_time_) stream_time_ = e.time;
        out.epochs.push_back(std::move(e));
      }
    } else if (n == 1005 || n == 1006) {
      auto p = rtcm::decode_station_position(*payload);
      if (!p) return gnss::Error{where(stats_.frames, n), p.error().message()};
      if (auto s = check_station(p->station_id, n); !s) return s.error();
      out.position = *p;
    } else if (n == 1033) {
      auto p = rtcm::decode_station_descriptors(*payload);
      if (!p) return gnss::Error{where(stats_.frames, n), p.error().message()};
      if (auto s = check_station(p->station_id, n); !s) return s.error();
      out.descriptors = *p;
    } else if (n == 1019) {
      auto e = rtcm::decode_gps_ephemeris(*payload, ref());
      if (!e) return gnss::Error{where(stats_.frames, n), e.error().message()};
      ++stats_.ephemerides;
      out.ephemerides.emplace_back(*e);
    } else if (n == 1045 || n == 1046) {
      auto e = rtcm::decode_galileo_ephemeris(*payload, ref());
      if (!e) return gnss::Error{where(stats_.frames, n), e.error().message()};
      ++stats_.ephemerides;
      out.ephemerides.emplace_back(*e);
    } else {
      ++stats_.ignored_messages;
    }
  }
  const auto& d = deframer_.diagnostics();
  if (stats_.frames > 0)
    if (auto s = after_first_frame(); !s) return s.error();
  if (stats_.frames == 0 && d.bytes_discarded > opt_.max_leading_garbage_bytes)
    return gnss::Error{where(1, 0), fmt::format("{} bytes without an RTCM 3 frame", d.bytes_discarded)};
  return out;
}

}  // namespace ldrn::server::ntrip

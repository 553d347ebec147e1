#include "common/rtcm/stream.hpp"

#include <fmt/format.h>

#include <cmath>
#include <set>
#include <variant>

#include "common/rtcm/ephemeris.hpp"
#include "common/rtcm/frame.hpp"
#include "common/rtcm/station.hpp"

namespace ldrn::rtcm {

namespace {

// Due when no message was sent yet, or interval_s of data time has passed (1 ms slack for
// epochs at exactly the interval), or time went backwards (a replay restarted).
bool due(const std::optional<gnss::GpsTime>& last, const gnss::GpsTime& t, double interval_s) {
  return !last || t - *last >= interval_s - 1e-3 || t < *last;
}

std::string period(double s) {
  if (s <= 0) return "0";
  if (std::abs(s - std::round(s)) < 1e-9) return fmt::format("{:.0f}", s);
  return fmt::format("{:g}", s);
}

std::string truncate(const std::string& s) { return s.substr(0, kMaxDescriptorChars); }

}  // namespace

void append_frame(std::vector<uint8_t>& out, const std::vector<uint8_t>& payload) {
  auto f = encode_frame(payload);
  if (f) out.insert(out.end(), f->begin(), f->end());
}

gnss::Result<std::optional<std::vector<uint8_t>>> EphemerisFrames::update(const nav::Ephemeris& eph) {
  const auto* k = std::get_if<nav::KeplerEph>(&eph);
  if (!k) return std::optional<std::vector<uint8_t>>{};  // SBAS GEO: no RTCM 3.3 message
  gnss::Result<std::vector<uint8_t>> payload = gnss::Error{"ephemeris", "system not sent"};
  int msg = 0;
  if (k->sat.sys == gnss::System::Gps) {
    payload = encode_gps_ephemeris(*k);
    msg = 1019;
  } else if (k->sat.sys == gnss::System::Galileo) {
    payload = encode_galileo_ephemeris(*k);
    msg = nav::is_inav(*k) ? 1046 : 1045;
  } else {
    return std::optional<std::vector<uint8_t>>{};
  }
  if (!payload) return payload.error();
  auto& e = frames_[{k->sat, msg}];
  const double toe = k->toe.seconds_since_epoch();
  if (e.iod == k->iode && e.toe_s == toe) return std::optional<std::vector<uint8_t>>{};
  e.iod = k->iode;
  e.toe_s = toe;
  e.frame.clear();
  append_frame(e.frame, *payload);
  return std::optional<std::vector<uint8_t>>{e.frame};
}

std::vector<uint8_t> EphemerisFrames::all() const {
  std::vector<uint8_t> out;
  for (const auto& [k, e] : frames_) out.insert(out.end(), e.frame.begin(), e.frame.end());
  return out;
}

StreamEncoder::StreamEncoder(StreamStation s, StreamOptions o)
    : station_(std::move(s)), opt_(o), enc_(MsmEncoderOptions{.station_id = o.station_id, .type = o.msm}) {}

std::vector<uint8_t> StreamEncoder::station_frames(bool arp, bool descriptor) const {
  std::vector<uint8_t> out;
  if (arp) {
    StationPosition p;
    p.station_id = opt_.station_id;
    p.reference_station = false;  // a physical station
    for (const auto& s : station_.signals) {
      p.gps |= s.sys == gnss::System::Gps;
      p.galileo |= s.sys == gnss::System::Galileo;
      p.glonass |= s.sys == gnss::System::Glonass;
    }
    p.r_arp_ecef_m = {station_.arp_ecef_m.x(), station_.arp_ecef_m.y(), station_.arp_ecef_m.z()};
    p.antenna_height_m = 0.0;
    if (auto pl = encode_station_position(p)) append_frame(out, *pl);
  }
  if (descriptor) {
    StationDescriptors d;
    d.station_id = opt_.station_id;
    d.antenna_descriptor = truncate(station_.antenna_type);
    d.receiver_type = truncate(station_.receiver_type);
    if (auto pl = encode_station_descriptors(d)) append_frame(out, *pl);
  }
  return out;
}

std::vector<uint8_t> StreamEncoder::on_epoch(const gnss::ObsEpoch& e, const EphemerisFrames& eph) {
  ++stats_.epochs_in;
  const auto& r = opt_.rates;
  const bool arp = due(last_arp_, e.time, r.arp_interval_s);
  const bool desc = due(last_desc_, e.time, r.descriptor_interval_s);
  if (arp) last_arp_ = e.time;
  if (desc) last_desc_ = e.time;
  std::vector<uint8_t> out = station_frames(arp, desc);
  if (r.msm_interval_s <= 0 || due(last_msm_, e.time, r.msm_interval_s)) {
    auto msgs = enc_.encode(e);
    if (!msgs) {
      ++stats_.encode_errors;
    } else {
      last_msm_ = e.time;
      for (const auto& m : *msgs) append_frame(out, m);
      ++stats_.epochs_sent;
      if (!stats_.first_time) stats_.first_time = e.time;
      stats_.last_time = e.time;
    }
  }
  if (eph.size() > 0 && due(last_eph_, e.time, r.ephemeris_interval_s)) {
    last_eph_ = e.time;
    const auto all = eph.all();
    out.insert(out.end(), all.begin(), all.end());
  }
  if (!out.empty()) ++stats_.frames;
  stats_.bytes += out.size();
  return out;
}

std::vector<uint8_t> StreamEncoder::header(const EphemerisFrames& eph) const {
  auto out = station_frames(true, true);
  const auto all = eph.all();
  out.insert(out.end(), all.begin(), all.end());
  return out;
}

std::string StreamEncoder::format_details() const {
  std::set<gnss::System> sys;
  for (const auto& s : station_.signals) sys.insert(s.sys);
  const auto& r = opt_.rates;
  const std::string msm = period(r.msm_interval_s <= 0 ? 0 : r.msm_interval_s);
  const int t = static_cast<int>(opt_.msm);  // 4 or 7: 1074/1077, ...
  std::string d = fmt::format("1006({}),1033({})", period(r.arp_interval_s), period(r.descriptor_interval_s));
  if (sys.count(gnss::System::Gps)) d += fmt::format(",{}({})", 1070 + t, msm);
  if (sys.count(gnss::System::Galileo)) d += fmt::format(",{}({})", 1090 + t, msm);
  if (sys.count(gnss::System::Sbas)) d += fmt::format(",{}({})", 1100 + t, msm);
  const std::string ep = period(r.ephemeris_interval_s);
  if (sys.count(gnss::System::Gps)) d += fmt::format(",1019({})", ep);
  if (sys.count(gnss::System::Galileo)) d += fmt::format(",1045({}),1046({})", ep, ep);
  return d;
}

}  // namespace ldrn::rtcm

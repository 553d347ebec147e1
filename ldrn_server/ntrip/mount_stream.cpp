#include "ldrn_server/ntrip/mount_stream.hpp"

#include <fmt/format.h>

#include <cmath>
#include <numbers>
#include <set>
#include <variant>

#include "common/rtcm/ephemeris.hpp"
#include "common/rtcm/frame.hpp"
#include "common/rtcm/station.hpp"

namespace ldrn::server::ntrip {

namespace {

// Due when no message was sent yet, or interval_s of data time has passed (1 ms slack for
// epochs at exactly the interval).
bool due(const std::optional<gnss::GpsTime>& last, const gnss::GpsTime& t, double interval_s) {
  return !last || t - *last >= interval_s - 1e-3 || t < *last;
}

std::string period(double s) {
  if (s <= 0) return "0";
  if (std::abs(s - std::round(s)) < 1e-9) return fmt::format("{:.0f}", s);
  return fmt::format("{:g}", s);
}

std::string truncate(const std::string& s) { return s.substr(0, rtcm::kMaxDescriptorChars); }

}  // namespace

void append_frame(std::vector<uint8_t>& out, const std::vector<uint8_t>& payload) {
  auto f = rtcm::encode_frame(payload);
  if (f) out.insert(out.end(), f->begin(), f->end());
}

gnss::Result<std::optional<std::vector<uint8_t>>> EphemerisFrames::update(const nav::Ephemeris& eph) {
  const auto* k = std::get_if<nav::KeplerEph>(&eph);
  if (!k) return std::optional<std::vector<uint8_t>>{};  // SBAS GEO: no RTCM 3.3 message
  gnss::Result<std::vector<uint8_t>> payload = gnss::Error{"ephemeris", "system not sent"};
  int msg = 0;
  if (k->sat.sys == gnss::System::Gps) {
    payload = rtcm::encode_gps_ephemeris(*k);
    msg = 1019;
  } else if (k->sat.sys == gnss::System::Galileo) {
    payload = rtcm::encode_galileo_ephemeris(*k);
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

MountStream::MountStream(StationDescription d, uint16_t rtcm_station_id, StreamRates rates)
    : desc_(std::move(d)), id_(rtcm_station_id), rates_(rates), enc_(rtcm::MsmEncoderOptions{rtcm_station_id}) {}

void MountStream::set_description(StationDescription d) { desc_ = std::move(d); }

std::vector<uint8_t> MountStream::station_frames(bool arp, bool descriptor) const {
  std::vector<uint8_t> out;
  if (arp) {
    rtcm::StationPosition p;
    p.station_id = id_;
    p.reference_station = false;  // a physical station
    for (const auto& s : desc_.signals) {
      p.gps |= s.sys == gnss::System::Gps;
      p.galileo |= s.sys == gnss::System::Galileo;
      p.glonass |= s.sys == gnss::System::Glonass;
    }
    p.r_arp_ecef_m = {desc_.arp_ecef_m.x(), desc_.arp_ecef_m.y(), desc_.arp_ecef_m.z()};
    p.antenna_height_m = 0.0;
    if (auto pl = rtcm::encode_station_position(p)) append_frame(out, *pl);
  }
  if (descriptor) {
    rtcm::StationDescriptors d;
    d.station_id = id_;
    d.antenna_descriptor = truncate(desc_.antenna_type);
    d.receiver_type = truncate(desc_.receiver_type);
    if (auto pl = rtcm::encode_station_descriptors(d)) append_frame(out, *pl);
  }
  return out;
}

std::vector<uint8_t> MountStream::on_epoch(const gnss::ObsEpoch& e, const EphemerisFrames& eph) {
  ++stats_.epochs_in;
  std::vector<uint8_t> out;
  const bool arp = due(last_arp_, e.time, rates_.arp_interval_s);
  const bool desc = due(last_desc_, e.time, rates_.descriptor_interval_s);
  if (arp) last_arp_ = e.time;
  if (desc) last_desc_ = e.time;
  out = station_frames(arp, desc);
  if (rates_.msm_interval_s <= 0 || due(last_msm_, e.time, rates_.msm_interval_s)) {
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
  if (eph.size() > 0 && due(last_eph_, e.time, rates_.ephemeris_interval_s)) {
    last_eph_ = e.time;
    const auto all = eph.all();
    out.insert(out.end(), all.begin(), all.end());
  }
  if (!out.empty()) ++stats_.frames;
  stats_.bytes += out.size();
  return out;
}

std::vector<uint8_t> MountStream::header(const EphemerisFrames& eph) const {
  auto out = station_frames(true, true);
  const auto all = eph.all();
  out.insert(out.end(), all.begin(), all.end());
  return out;
}

std::string MountStream::format_details() const {
  std::set<gnss::System> sys;
  for (const auto& s : desc_.signals) sys.insert(s.sys);
  const std::string msm = period(rates_.msm_interval_s <= 0 ? 0 : rates_.msm_interval_s);
  std::string d = fmt::format("1006({}),1033({})", period(rates_.arp_interval_s), period(rates_.descriptor_interval_s));
  if (sys.count(gnss::System::Gps)) d += fmt::format(",1077({})", msm);
  if (sys.count(gnss::System::Galileo)) d += fmt::format(",1097({})", msm);
  if (sys.count(gnss::System::Sbas)) d += fmt::format(",1107({})", msm);
  const std::string ep = period(rates_.ephemeris_interval_s);
  if (sys.count(gnss::System::Gps)) d += fmt::format(",1019({})", ep);
  if (sys.count(gnss::System::Galileo)) d += fmt::format(",1045({}),1046({})", ep, ep);
  return d;
}

StrRecord MountStream::str_record(char authentication) const {
  StrRecord r;
  r.mountpoint = desc_.mountpoint;
  r.identifier = desc_.name.empty() ? desc_.mountpoint : desc_.name;
  r.format_details = format_details();
  std::set<gnss::System> sys;
  std::set<char> bands;
  for (const auto& s : desc_.signals) {
    sys.insert(s.sys);
    bands.insert(s.band);
  }
  r.carrier = bands.empty() ? 0 : (bands.size() > 1 ? 2 : 1);
  std::string ns;
  auto add = [&](gnss::System s, const char* n) {
    if (!sys.count(s)) return;
    if (!ns.empty()) ns.push_back('+');
    ns.append(n);
  };
  add(gnss::System::Gps, "GPS");
  add(gnss::System::Galileo, "GAL");
  add(gnss::System::Sbas, "SBAS");
  r.nav_system = ns;
  const auto g = gnss::geodetic_from_ecef(desc_.arp_ecef_m);
  r.lat_deg = g.lat_rad * 180.0 / std::numbers::pi;
  r.lon_deg = g.lon_rad * 180.0 / std::numbers::pi;
  r.nmea = false;
  r.authentication = authentication;
  if (stats_.first_time && stats_.last_time && *stats_.last_time - *stats_.first_time > 0.5)
    r.bitrate_bps = static_cast<int>(std::lround(8.0 * static_cast<double>(stats_.bytes) /
                                                 (*stats_.last_time - *stats_.first_time)));
  return r;
}

}  // namespace ldrn::server::ntrip

#include "ldrn_server/ntrip/mount_stream.hpp"

#include <cmath>
#include <numbers>
#include <set>

namespace ldrn::server::ntrip {

namespace {
rtcm::StreamStation stream_station(const StationDescription& d) {
  return rtcm::StreamStation{d.arp_ecef_m, d.antenna_type, d.receiver_type, d.signals};
}
}  // namespace

MountStream::MountStream(StationDescription d, uint16_t rtcm_station_id, StreamRates rates)
    : desc_(std::move(d)), enc_(stream_station(desc_), rtcm::StreamOptions{rtcm_station_id, rtcm::MsmType::Msm7, rates}) {}

void MountStream::set_description(StationDescription d) {
  desc_ = std::move(d);
  enc_.set_station(stream_station(desc_));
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
  if (stats().first_time && stats().last_time && *stats().last_time - *stats().first_time > 0.5)
    r.bitrate_bps = static_cast<int>(std::lround(8.0 * static_cast<double>(stats().bytes) /
                                                 (*stats().last_time - *stats().first_time)));
  return r;
}

}  // namespace ldrn::server::ntrip

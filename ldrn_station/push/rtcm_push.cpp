#include "ldrn_station/push/rtcm_push.hpp"

namespace ldrn::station {

RtcmPushOptions rtcm_push_options(const NtripPushConfig& c) {
  RtcmPushOptions o;
  auto& r = o.caster.request;
  r.version = c.version == 1 ? ntrip::PushVersion::kV1 : ntrip::PushVersion::kV2;
  r.host = c.host;
  r.port = c.port;
  r.mountpoint = c.mountpoint;
  r.user = c.user;
  r.password = c.password;
  o.caster.reconnect_interval_s = c.reconnect_interval_s;
  o.caster.queue_max_bytes = static_cast<std::size_t>(c.queue_max_bytes);
  o.stream.station_id = static_cast<uint16_t>(c.rtcm_station_id);
  o.stream.msm = c.msm == 4 ? rtcm::MsmType::Msm4 : rtcm::MsmType::Msm7;
  o.stream.rates.msm_interval_s = c.msm_interval_s;
  o.stream.rates.arp_interval_s = c.arp_interval_s;
  o.stream.rates.descriptor_interval_s = c.descriptor_interval_s;
  o.stream.rates.ephemeris_interval_s = c.ephemeris_interval_s;
  return o;
}

RtcmPush::RtcmPush(RtcmPushOptions o) : opt_(o), enc_(rtcm::StreamStation{}, o.stream), client_(o.caster) {}

void RtcmPush::on_station(rtcm::StreamStation s) {
  enc_.set_station(std::move(s));
  have_station_ = true;
  client_.set_header(enc_.header(eph_));
}

void RtcmPush::on_ephemeris(const nav::Ephemeris& e) { store_.add(e); }

void RtcmPush::on_epoch(const gnss::ObsEpoch& e) {
  if (!have_station_) return;  // no position to send yet
  std::vector<uint8_t> out;
  for (const auto& s : e.sats) {
    const nav::Ephemeris* cur = store_.select(s.sat, e.time);
    if (!cur) continue;
    auto f = eph_.update(*cur);
    if (!f) {
      ++eph_errors_;
      continue;
    }
    if (f->has_value()) out.insert(out.end(), (*f)->begin(), (*f)->end());
  }
  if (!out.empty()) client_.set_header(enc_.header(eph_));
  auto due = enc_.on_epoch(e, eph_);
  out.insert(out.end(), due.begin(), due.end());
  client_.send(std::move(out));
}

}  // namespace ldrn::station

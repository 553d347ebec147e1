#include "ldrn_server/ntrip/ntrip_service.hpp"

#include <fmt/format.h>

#include <chrono>

#include "proto/convert.hpp"

namespace ldrn::server::ntrip {

namespace {

// The wall clock as GPST (UNIX time + the GPS-UTC offset of the leap-second table).
gnss::GpsTime wall_gpst() {
  const auto ns = std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::system_clock::now().time_since_epoch()).count();
  constexpr int64_t kGpsEpochUnix_s = 315964800;
  auto t = gnss::GpsTime::from_seconds(ns / 1'000'000'000 - kGpsEpochUnix_s, static_cast<double>(ns % 1'000'000'000) * 1e-9);
  return t + static_cast<double>(gnss::leap_seconds_at_gps(t));
}

}  // namespace

NtripService::NtripService(const NtripConfig& c) : cfg_(c) {
  rates_.msm_interval_s = c.msm_interval_s;
  rates_.arp_interval_s = c.arp_interval_s;
  rates_.descriptor_interval_s = c.descriptor_interval_s;
  rates_.ephemeris_interval_s = c.ephemeris_interval_s;
}

NtripService::~NtripService() {
  if (caster_) caster_->stop();
}

gnss::Result<std::unique_ptr<NtripService>> NtripService::start(const NtripConfig& c) {
  std::unique_ptr<NtripService> s(new NtripService(c));
  CasterOptions o;
  o.bind = c.bind;
  o.port = c.port;
  o.tls_cert = c.tls_cert;
  o.tls_key = c.tls_key;
  if (!c.users_file.empty()) {
    auto u = Users::load(c.users_file);
    if (!u) return u.error();
    o.users = std::move(*u);
    s->auth_ = 'B';
  }
  o.max_clients = static_cast<std::size_t>(c.max_clients);
  o.max_clients_per_address = static_cast<std::size_t>(c.max_clients_per_address);
  o.max_uploads = static_cast<std::size_t>(c.max_uploads);
  o.client_queue_max_bytes = static_cast<std::size_t>(c.client_queue_max_bytes);
  o.request_timeout_s = c.request_timeout_s;
  o.near_gga_timeout_s = c.near_gga_timeout_s;
  o.near_switch_margin_m = c.near_switch_margin_m;
  o.cas.host = c.bind;
  o.cas.port = c.port;
  NtripService* self = s.get();
  s->caster_ = std::make_unique<Caster>(
      std::move(o), [self](UploadEvent&& e) { return self->on_upload(std::move(e)); },
      [self] { return self->reference_time(); });
  auto p = s->caster_->start();
  if (!p) return p.error();
  s->port_ = *p;
  return s;
}

gnss::GpsTime NtripService::reference_time() const {
  const int64_t ns = network_time_ns_.load();
  return ns ? gnss::gps_from_ns(ns) : wall_gpst();
}

void NtripService::set_network_time(const std::optional<gnss::GpsTime>& t) {
  if (t) network_time_ns_ = gnss::gps_ns(*t);
}

void NtripService::refresh_mount(const std::string& id) {
  auto it = mounts_.find(id);
  if (it == mounts_.end()) return;
  MountInfo m;
  m.name = id;
  m.str = it->second.str_record(auth_);
  m.arp_ecef_m = it->second.description().arp_ecef_m;
  m.header = it->second.header(eph_);
  caster_->set_mount(std::move(m));
}

void NtripService::on_info(const proto::StationInfoMsg& s, bool from_upload) {
  if (!from_upload) {
    std::lock_guard lk(mu_);
    dds_stations_.insert(s.station_id);
  }
  StationDescription d;
  d.mountpoint = s.station_id;
  d.name = s.name.empty() ? s.station_id : s.name;
  d.arp_ecef_m = s.arp_ecef_m;
  d.antenna_type = s.antenna_type;
  d.receiver_type = s.receiver_type;
  d.signals = s.signals;
  auto it = mounts_.find(s.station_id);
  if (it == mounts_.end()) {
    mounts_.emplace(s.station_id, MountStream(d, next_rtcm_id_, rates_));
    next_rtcm_id_ = static_cast<uint16_t>(next_rtcm_id_ % 4095 + 1);
  } else {
    it->second.set_description(d);
  }
  refresh_mount(s.station_id);
}

void NtripService::on_epoch(const proto::ObservationMsg& m) {
  auto it = mounts_.find(m.source_id);
  if (it == mounts_.end()) return;  // no StationInfo yet (the node holds such epochs itself)
  const uint64_t sent = it->second.stats().epochs_sent;
  auto bytes = it->second.on_epoch(m.epoch, eph_);
  if (!bytes.empty()) caster_->publish(m.source_id, std::move(bytes));
  // The sourcetable's bitrate and the header: refreshed every 10 epochs sent.
  const uint64_t now_sent = it->second.stats().epochs_sent;
  if (now_sent != sent && now_sent % 10 == 1) refresh_mount(m.source_id);
}

void NtripService::on_ephemeris(const nav::Ephemeris& e) {
  auto f = eph_.update(e);
  if (!f) {
    ++eph_errors_;
    return;
  }
  if (!f->has_value()) return;
  // A new record goes to every mountpoint at once.
  for (const auto& [id, m] : mounts_) caster_->publish(id, **f);
}

uint64_t NtripService::encode_errors() const {
  uint64_t n = eph_errors_;
  for (const auto& [id, m] : mounts_) n += m.stats().encode_errors + m.stats().ephemeris_errors;
  return n;
}

Uploaded NtripService::take_uploads() {
  Uploaded out;
  {
    std::lock_guard lk(mu_);
    out = std::move(inbox_);
    inbox_ = {};
    const auto now = std::chrono::steady_clock::now();
    const auto keep = std::chrono::duration_cast<std::chrono::steady_clock::duration>(std::chrono::duration<double>(cfg_.upload_mount_keep_s));
    for (auto it = ended_.begin(); it != ended_.end();) {
      if (now - it->second < keep) {
        ++it;
        continue;
      }
      out.removed.push_back(it->first);
      it = ended_.erase(it);
    }
  }
  for (const auto& id : out.removed) {  // the node's thread owns mounts_
    mounts_.erase(id);
    caster_->remove_mount(id);
  }
  return out;
}

gnss::Status NtripService::on_upload(UploadEvent&& e) {
  std::lock_guard lk(mu_);
  const std::string& id = e.mountpoint;
  switch (e.kind) {
    case UploadEvent::Kind::kStart: {
      if (auto s = proto::check_id(id, "mountpoint"); !s) return s.error();
      if (dds_stations_.count(id)) return gnss::Error{"mountpoint " + id, "is a network (DDS) station"};
      uploads_[id] = UploadState{};
      ended_.erase(id);  // back within upload_mount_keep_s: the mountpoint stays
      return {};
    }
    case UploadEvent::Kind::kError:
      inbox_.errors.push_back(e.error);
      uploads_.erase(id);
      ended_[id] = std::chrono::steady_clock::now();
      return {};
    case UploadEvent::Kind::kEnd:
      uploads_.erase(id);
      ended_[id] = std::chrono::steady_clock::now();
      return {};
    case UploadEvent::Kind::kData:
      break;
  }
  auto& u = uploads_[id];
  auto& d = e.data;
  bool info_changed = false;
  for (const auto& ep : d.epochs)
    for (const auto& s : ep.sats)
      for (const auto& o : s.signals) info_changed |= u.signals.insert(o.sig).second;
  if (d.descriptors) {
    info_changed |= u.antenna != d.descriptors->antenna_descriptor || u.receiver != d.descriptors->receiver_type;
    u.antenna = d.descriptors->antenna_descriptor;
    u.receiver = d.descriptors->receiver_type;
  }
  if (d.position) {
    const gnss::Vec3 r(d.position->r_arp_ecef_m[0], d.position->r_arp_ecef_m[1], d.position->r_arp_ecef_m[2]);
    if (!u.info || (u.info->arp_ecef_m - r).norm() > 1e-3) {
      if (!u.info) u.info.emplace();
      u.info->arp_ecef_m = r;
      info_changed = true;
    }
  }
  if (u.info && info_changed) {
    u.info->station_id = id;
    u.info->name = id + " (NTRIP upload)";
    u.info->antenna_type = u.antenna;
    u.info->receiver_type = u.receiver;
    u.info->signals.assign(u.signals.begin(), u.signals.end());
    inbox_.infos.push_back(*u.info);
  }
  const auto now_ns = std::chrono::duration_cast<std::chrono::nanoseconds>(
                          std::chrono::system_clock::now().time_since_epoch()).count();
  if (u.info && !u.held.empty()) {  // the epochs held for want of a position go first
    for (auto& m : u.held) inbox_.epochs.push_back(std::move(m));
    u.held.clear();
  }
  for (auto& ep : d.epochs) {
    proto::ObservationMsg m;
    m.source_id = id;
    m.kind = proto::SourceKind::kStation;
    m.seq = u.seq++;
    m.epoch = std::move(ep);
    m.publish_wall_ns = now_ns;
    if (u.info) {
      inbox_.epochs.push_back(std::move(m));
    } else if (u.held.size() < kMaxHeldEpochs) {
      u.held.push_back(std::move(m));
    }
  }
  for (auto& eph : d.ephemerides) inbox_.ephemerides.push_back(proto::EphemerisMsg{id, std::move(eph)});
  return {};
}

}  // namespace ldrn::server::ntrip

#include "ldrn_station/app/station_node.hpp"

#include <chrono>
#include <cstdlib>
#include <fmt/format.h>
#include <thread>

#include "common/gnss/constants.hpp"
#include "common/gnss/frames.hpp"
#include "common/nav/rinex_nav.hpp"
#include "common/rinex/antenna_delta.hpp"
#include "common/rinex/obs.hpp"
#include "proto/dds.hpp"
#include "ldrn_station/pipeline/lnav_prediction.hpp"
#include "ldrn_station/pipeline/observed_symbols.hpp"
#include "common/gnss/replay_clock.hpp"

namespace ldrn::station {

namespace {

using Clock = std::chrono::system_clock;

std::vector<gnss::Signal> header_signals(const rinex::ObsHeader& h) {
  std::vector<gnss::Signal> out;
  for (const auto& [sys, codes] : h.obs_types)
    for (const auto& c : codes)
      if (c.size() == 3 && c[0] == 'C') {
        gnss::Signal s{sys, c[1], c[2]};
        if (std::find(out.begin(), out.end(), s) == out.end() && out.size() < proto::kMaxStationSignals) out.push_back(s);
      }
  return out;
}

struct Publishers {
  proto::MsgWriter<proto::StationInfoMsg> info;
  proto::MsgWriter<proto::ObservationMsg> obs;
  proto::MsgWriter<proto::EphemerisMsg> eph;
  proto::MsgWriter<proto::HeartbeatMsg> hb;
  proto::MsgWriter<proto::BitStreamMsg> bits;
};

gnss::Result<Publishers> make_publishers(const proto::Participant& p) {
  using namespace proto;
  auto info = MsgWriter<StationInfoMsg>::create(p, topics::kStationInfo, QosProfile::kState);
  if (!info) return info.error();
  auto obs = MsgWriter<ObservationMsg>::create(p, topics::kObservation, QosProfile::kArchive);
  if (!obs) return obs.error();
  auto eph = MsgWriter<EphemerisMsg>::create(p, topics::kEphemeris, QosProfile::kState);
  if (!eph) return eph.error();
  auto hb = MsgWriter<HeartbeatMsg>::create(p, topics::kHeartbeat, QosProfile::kHeartbeat);
  if (!hb) return hb.error();
  auto bits = MsgWriter<BitStreamMsg>::create(p, topics::kBitStream, QosProfile::kArchive);
  if (!bits) return bits.error();
  return Publishers{std::move(*info), std::move(*obs), std::move(*eph), std::move(*hb), std::move(*bits)};
}

class Node {
 public:
  Node(const StationArgs& a, StationConfig cfg, Publishers pubs, proto::StationInfoMsg info, nav::NavFile nav,
       std::optional<ObservedSymbols> observed)
      : a_(a), cfg_(std::move(cfg)), pubs_(std::move(pubs)), info_(std::move(info)), nav_(std::move(nav)),
        observed_(std::move(observed)) {
    nav::load_into(store_, nav_);
  }

  // Publishes the periodic messages that are due; called often from the replay loop.
  void service(Clock::time_point now, const std::optional<gnss::GpsTime>& data_t) {
    if (now >= next_info_) {
      report(pubs_.info.write(info_));
      next_info_ = now + secs(cfg_.station_info_period_s);
    }
    if (now >= next_eph_) {
      for (const auto& e : nav_.ephemerides) {
        if (report(pubs_.eph.write(proto::EphemerisMsg{cfg_.id, e}))) ++sum_.ephemerides_published;
      }
      next_eph_ = now + secs(cfg_.ephemeris_period_s);
    }
    if (now >= next_hb_) {
      proto::HeartbeatMsg h;
      h.node_id = cfg_.id;
      h.kind = proto::SourceKind::kStation;
      h.seq = hb_seq_++;
      h.wall_ns = proto::wall_now_ns();
      h.last_data_time = data_t;
      h.published = sum_.epochs_published;
      h.health = sum_.write_errors ? proto::Health::kDegraded : proto::Health::kOk;
      h.detail = fmt::format("{} epochs, {} write errors", sum_.epochs_published, sum_.write_errors);
      report(pubs_.hb.write(h));
      next_hb_ = now + secs(cfg_.heartbeat_period_s);
    }
  }

  // Sleeps until `until`, servicing periodic messages; false when stopped.
  bool wait_until(Clock::time_point until, const std::atomic<bool>& stop, const std::optional<gnss::GpsTime>& data_t) {
    for (;;) {
      if (stop.load()) return false;
      const auto now = Clock::now();
      service(now, data_t);
      if (now >= until) return true;
      std::this_thread::sleep_for(std::min<Clock::duration>(until - now, std::chrono::milliseconds(20)));
    }
  }

  // LNAV predictions of the subframe after the next edge, for the GPS satellites of epoch e.
  void predict_bits(const gnss::ObsEpoch& e) {
    if (!cfg_.lnav_predictions || store_.size() == 0) return;
    const gnss::GpsTime edge = next_subframe_edge(e.time);
    if (last_edge_ && edge <= *last_edge_) return;
    last_edge_ = edge;
    for (const auto& s : e.sats) {
      if (s.sat.sys != gnss::System::Gps) continue;
      auto p = predict_lnav_subframe(store_, s.sat, edge, cfg_.id);
      if (!p) {
        // "no ephemeris" is expected for a satellite the station has not yet heard; every other
        // failure (a value that does not fit its LNAV field) is counted and the first few logged.
        if (store_.select(s.sat, edge)) {
          ++sum_.lnav_prediction_errors;
          if (sum_.lnav_prediction_errors <= 10)
            fmt::print(stderr, "ldrn_station[{}]: LNAV prediction not published: {}\n", cfg_.id, p.error().message());
        }
        continue;
      }
      if (report(pubs_.bits.write(*p))) ++sum_.bitstreams_published;
    }
  }

  // Symbols of the seconds received by epoch e, as this station observed them.
  void observe_symbols(const gnss::ObsEpoch& e) {
    if (!observed_) return;
    for (auto& m : observed_->on_epoch(e))
      if (report(pubs_.bits.write(m))) ++sum_.observed_streams_published;
  }

  bool publish_epoch(gnss::ObsEpoch e) {
    predict_bits(e);
    observe_symbols(e);
    proto::ObservationMsg m;
    m.source_id = cfg_.id;
    m.kind = proto::SourceKind::kStation;
    m.seq = seq_++;
    m.epoch = std::move(e);
    // Drop signals beyond the wire bound rather than the whole epoch.
    m.publish_wall_ns = proto::wall_now_ns();
    if (report(pubs_.obs.write(m))) {
      ++sum_.epochs_published;
      return true;
    }
    return false;
  }

  StationSummary& summary() { return sum_; }
  const std::optional<ObservedSymbols>& observed() const { return observed_; }

 private:
  static Clock::duration secs(double s) {
    return std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(s));
  }
  bool report(const gnss::Status& s) {
    if (s) return true;
    ++sum_.write_errors;
    if (sum_.write_errors <= 10) fmt::print(stderr, "ldrn_station[{}]: {}\n", cfg_.id, s.error().message());
    return false;
  }

  const StationArgs& a_;
  StationConfig cfg_;
  Publishers pubs_;
  proto::StationInfoMsg info_;
  nav::NavFile nav_;
  nav::NavStore store_;
  std::optional<ObservedSymbols> observed_;
  std::optional<gnss::GpsTime> last_edge_;
  StationSummary sum_;
  uint32_t seq_ = 0, hb_seq_ = 0;
  Clock::time_point next_info_{}, next_eph_{}, next_hb_{};
};

}  // namespace

int run_station(const StationArgs& a, const std::atomic<bool>& stop, StationSummary* summary_out) {
  auto cfg = load_station_config(a.config_path);
  if (!cfg) {
    fmt::print(stderr, "error: {}\n", cfg.error().message());
    return 2;
  }
  if (a.domain_id) cfg->domain_id = *a.domain_id;
  if (!(a.speed > 0) || a.speed > 1000) {
    fmt::print(stderr, "error: --speed must be in (0, 1000]\n");
    return 2;
  }
  nav::NavFile nav;
  for (const auto& p : a.nav_paths) {
    auto nf = nav::read_nav(p);
    if (!nf) {
      fmt::print(stderr, "error: {}\n", nf.error().message());
      return 2;
    }
    for (auto& e : nf->ephemerides) nav.ephemerides.push_back(std::move(e));
    if (nf->klobuchar.valid) nav.klobuchar = nf->klobuchar;
  }
  auto reader = rinex::ObsReader::open(a.rinex_path);
  if (!reader) {
    fmt::print(stderr, "error: {}\n", reader.error().message());
    return 2;
  }
  const auto& h = reader->header();
  proto::StationInfoMsg info;
  info.station_id = cfg->id;
  info.name = cfg->name.empty() ? h.marker_name.substr(0, proto::kMaxNameChars) : cfg->name;
  if (cfg->arp_ecef_m) {
    info.arp_ecef_m = {(*cfg->arp_ecef_m)[0], (*cfg->arp_ecef_m)[1], (*cfg->arp_ecef_m)[2]};
  } else if (cfg->arp_llh) {
    info.arp_ecef_m = gnss::ecef_from_geodetic(
        {(*cfg->arp_llh)[0] * gnss::kDegToRad, (*cfg->arp_llh)[1] * gnss::kDegToRad, (*cfg->arp_llh)[2]});
  } else if (const auto arp = rinex::header_arp_ecef_m(h)) {
    info.arp_ecef_m = *arp;  // APPROX POSITION XYZ + ANTENNA: DELTA H/E/N, as `ldrn_rover rtk` takes it
  } else {
    fmt::print(stderr, "error: {}: no station.arp_ecef_m/arp_llh and no APPROX POSITION XYZ in {}\n", a.config_path,
               a.rinex_path);
    return 2;
  }
  info.antenna_type = (cfg->antenna_type.empty() ? h.antenna_type : cfg->antenna_type).substr(0, proto::kMaxIdChars);
  info.receiver_type = (cfg->receiver_type.empty() ? h.receiver_type : cfg->receiver_type).substr(0, proto::kMaxIdChars);
  info.signals = header_signals(h);

  std::optional<ObservedSymbols> observed;
  const std::string symbols_path = a.symbols_path.empty() ? cfg->symbols_log : a.symbols_path;
  if (!symbols_path.empty()) {
    auto log = nav::codecs::SymbolLogReader::open(symbols_path);
    if (!log) {
      fmt::print(stderr, "error: {}\n", log.error().message());
      return 2;
    }
    ObservedSymbolOptions so;
    so.signals = cfg->symbol_signals;
    so.error_model = cfg->symbol_errors_cn0 ? SymbolErrorModel::kCn0 : SymbolErrorModel::kNone;
    so.extra_error_rate = cfg->symbol_extra_error_rate;
    so.seed = cfg->symbol_seed;
    observed.emplace(std::move(*log), so, cfg->id);
  }

  auto part = proto::Participant::create(cfg->domain_id);
  if (!part) {
    fmt::print(stderr, "error: {}\n", part.error().message());
    return 2;
  }
  auto pubs = make_publishers(*part);
  if (!pubs) {
    fmt::print(stderr, "error: {}\n", pubs.error().message());
    return 2;
  }
  if (cfg->wait_subscribers > 0) {
    const int m = pubs->obs.wait_matched(cfg->wait_subscribers,
                                         std::chrono::milliseconds(static_cast<int64_t>(cfg->wait_timeout_s * 1000)));
    if (m < cfg->wait_subscribers) {
      fmt::print(stderr, "error: ldrn_station[{}]: {} of {} subscribers matched after {} s\n", cfg->id, m,
                 cfg->wait_subscribers, cfg->wait_timeout_s);
      return 3;
    }
  }
  const std::string id = cfg->id;
  Node node(a, *cfg, std::move(*pubs), info, std::move(nav), std::move(observed));

  // First epoch and the start time.
  std::optional<gnss::ObsEpoch> ep = reader->next();
  if (!ep) {
    fmt::print(stderr, "error: {}: no observation epochs\n", a.rinex_path);
    return 2;
  }
  const gnss::GpsTime file_t0 = ep->time;
  gnss::GpsTime start_t = file_t0;
  if (!a.start.empty()) {
    char* end = nullptr;
    const double off = std::strtod(a.start.c_str(), &end);
    if (end && *end == 0 && end != a.start.c_str()) {
      start_t = file_t0 + off;
    } else {
      auto t = gnss::parse_gps_time(a.start);
      if (!t) {
        fmt::print(stderr, "error: --start: {}\n", t.error().message());
        return 2;
      }
      start_t = *t;
    }
  }
  while (ep && ep->time < start_t - 1e-6) ep = reader->next();
  if (!ep) {
    fmt::print(stderr, "error: --start {} is after the last epoch of {}\n", a.start, a.rinex_path);
    return 2;
  }
  gnss::ReplayClock clock{ep->time, a.sync_wall_s ? gnss::wall_from_unix_s(*a.sync_wall_s) : Clock::now(), a.speed};
  if (!a.quiet)
    fmt::print(stderr, "ldrn_station[{}]: replaying {} from {} at {}x (domain {})\n", id, a.rinex_path,
               ep->time.to_string(), a.speed, cfg->domain_id);
  double shift_s = 0;  // --loop: added to every time of later passes
  gnss::GpsTime last_t = ep->time;
  std::optional<gnss::GpsTime> published_t;
  int rc = 0;
  for (;;) {
    if (!ep) {
      if (!a.loop) break;
      auto r2 = rinex::ObsReader::open(a.rinex_path);
      if (!r2) {
        fmt::print(stderr, "error: {}\n", r2.error().message());
        rc = 2;
        break;
      }
      *reader = std::move(*r2);
      ep = reader->next();
      const double interval = reader->header().interval_s.value_or(1.0);
      shift_s = (last_t - ep->time) + interval;
      continue;
    }
    ep->time = ep->time + shift_s;
    last_t = ep->time;
    if (!node.wait_until(clock.wall_at(ep->time), stop, published_t)) break;
    const gnss::GpsTime t = ep->time;
    if (node.publish_epoch(std::move(*ep))) published_t = t;
    if (a.max_epochs && node.summary().epochs_published >= *a.max_epochs) break;
    ep = reader->next();
  }
  if (reader->fatal_error()) {
    fmt::print(stderr, "error: {}\n", reader->fatal_error()->message());
    rc = 2;
  }
  // Let reliable readers acknowledge the last samples before the participant goes away.
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  const auto& s = node.summary();
  if (!a.quiet) {
    fmt::print(stderr,
               "ldrn_station[{}]: {} epochs, {} ephemeris messages, {} LNAV bit predictions published ({} not encodable), "
               "{} write errors\n",
               id, s.epochs_published, s.ephemerides_published, s.bitstreams_published, s.lnav_prediction_errors,
               s.write_errors);
    if (const auto& o = node.observed()) {
      const auto& c = o->counts();
      fmt::print(stderr,
                 "ldrn_station[{}]: observed symbols from {}: {} streams published, {} symbols in error, {} seconds not "
                 "tracked, {} before the start or in gaps, {} bad log lines\n",
                 id, o->log().path(), s.observed_streams_published, c.symbols_flipped, c.not_tracked,
                 c.before_start_or_gap, o->log().bad_lines());
      for (const auto& e : o->log().first_errors()) fmt::print(stderr, "ldrn_station[{}]: skipped: {}\n", id, e);
    }
  }
  if (summary_out) *summary_out = s;
  return rc;
}

}  // namespace ldrn::station

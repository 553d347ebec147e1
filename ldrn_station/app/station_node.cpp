#include "ldrn_station/app/station_node.hpp"

#include <chrono>
#include <algorithm>
#include <cstdio>
#include <memory>
#include <map>
#include <cstdlib>
#include <functional>
#include <fmt/format.h>
#include <fmt/ranges.h>
#include <thread>

#include "common/gnss/constants.hpp"
#include "common/gnss/frames.hpp"
#include "common/nav/codecs/lnav_prediction.hpp"
#include "common/nav/nav_store.hpp"
#include "common/sdr/config/receiver_config.hpp"
#include "ldrn_station/frontend/paced_source.hpp"
#include "ldrn_station/frontend/receiver_source.hpp"
#include "ldrn_station/frontend/rinex_replay_source.hpp"
#include "ldrn_station/pipeline/lnav_prediction.hpp"
#include "ldrn_station/pipeline/sbas_batches.hpp"
#include "ldrn_station/pipeline/realtime_report.hpp"
#include "ldrn_station/push/rtcm_push.hpp"
#include "proto/dds.hpp"

namespace ldrn::station {

namespace {

using Clock = std::chrono::system_clock;

struct Publishers {
  proto::MsgWriter<proto::StationInfoMsg> info;
  proto::ObservationWriterV2 obs;  // ldrn_v2_observation: with the receiver's tracking flags
  proto::MsgWriter<proto::EphemerisMsg> eph;
  proto::MsgWriter<proto::HeartbeatMsg> hb;
  proto::MsgWriter<proto::BitStreamMsg> bits;
};

// The station's own topics in its partition "station/<id>" ([dds] station_partition; the server
// attributes their samples by it), the heartbeat in the default partition.
gnss::Result<Publishers> make_publishers(const proto::Participant& p, const StationConfig& cfg) {
  using namespace proto;
  const Partitions own = cfg.station_partition ? Partitions{partitions::station(cfg.id)} : Partitions{};
  auto info = MsgWriter<StationInfoMsg>::create(p, topics::kStationInfo, QosProfile::kState, own);
  if (!info) return info.error();
  auto obs = ObservationWriterV2::create(p, topics::kObservationV2, QosProfile::kArchive, own);
  if (!obs) return obs.error();
  auto eph = MsgWriter<EphemerisMsg>::create(p, topics::kEphemeris, QosProfile::kState, own);
  if (!eph) return eph.error();
  auto hb = MsgWriter<HeartbeatMsg>::create(p, topics::kHeartbeat, QosProfile::kHeartbeat);
  if (!hb) return hb.error();
  auto bits = MsgWriter<BitStreamMsg>::create(p, topics::kBitStream, QosProfile::kArchive, own);
  if (!bits) return bits.error();
  return Publishers{std::move(*info), std::move(*obs), std::move(*eph), std::move(*hb), std::move(*bits)};
}

// The station's publishing side: everything it knows arrives through on_ephemeris /
// on_klobuchar / on_symbols / publish_epoch (from an ObservationSource, frontend/), and it
// publishes StationInfo, Ephemeris and Heartbeat periodically (service) and the rest as it comes.
class Node {
 public:
  Node(StationConfig cfg, Publishers pubs, proto::StationInfoMsg info)
      : cfg_(std::move(cfg)), pubs_(std::move(pubs)), info_(std::move(info)) {}

  // A broadcast ephemeris the station now knows: used for LNAV predictions and republished
  // every ephemeris_period_s with the others.
  void on_ephemeris(const nav::Ephemeris& e) {
    ++sum_.ephemerides_received;
    ephemerides_.push_back(e);
    store_.add(e);
    for (auto& p : pushes_) p->on_ephemeris(e);
  }
  // A caster this station pushes its RTCM stream to ([[ntrip_push]]), started.
  void add_push(std::unique_ptr<RtcmPush> p) {
    p->on_station(rtcm::StreamStation{info_.arp_ecef_m, info_.antenna_type, info_.receiver_type, info_.signals});
    for (const auto& e : ephemerides_) p->on_ephemeris(e);
    pushes_.push_back(std::move(p));
  }
  const std::vector<std::unique_ptr<RtcmPush>>& pushes() const { return pushes_; }
  void on_klobuchar(const nav::KlobucharCoeffs& k) { store_.set_klobuchar(k); }
  // Where the heartbeat's strict-real-time figures come from (a paced receiver source).
  void set_realtime(std::function<std::optional<source::RealtimeStatus>()> f) { realtime_ = std::move(f); }
  void on_navigation(const NavigationUpdate& u) {
    for (const auto& e : u.ephemerides) on_ephemeris(e);
    if (u.klobuchar) on_klobuchar(*u.klobuchar);
    for (const auto& o : u.lnav_subframes) on_lnav_subframe(o);
  }
  // A subframe the receiver decoded: the copy the next predictions of that subframe (SF1-3) or
  // page (SF4/5) are made from.
  void on_lnav_subframe(const source::ObservedLnavSubframe& o) {
    if (observed_[o.sat].add(o.subframe, o.t_start)) ++sum_.lnav_content_changes;
  }
  // Navigation symbols as observed (BitStream kind observed): published with the next epoch,
  // after that epoch's LNAV predictions (the order a station has always published them in).
  void on_symbols(std::vector<nav::SymbolStream> streams) {
    for (auto& s : streams) pending_symbols_.push_back(std::move(s));
  }
  // Observed symbols due now (the receiver's SBAS batches): published at once, each symbol's
  // latency from its last sample's arrival to the write's return recorded.
  void on_due_symbols(std::vector<DueSymbols> due) {
    for (auto& d : due) {
      const size_t n = d.stream.size();
      std::optional<nav::SymbolStream> logged;
      if (published_log_) logged = d.stream;
      if (!report(pubs_.bits.write(own(std::move(d.stream))))) continue;
      const auto now = Clock::now();
      ++sum_.observed_streams_published;
      ++sum_.sbas_streams_published;
      sum_.sbas_symbols_published += n;
      auto& hist = d.corrected ? latency_corrected_ : latency_;
      for (const auto& w : d.last_sample_wall) hist.add(std::chrono::duration<double>(now - w).count());
      if (logged && !d.last_sample_wall.empty())
        log_published(*logged, std::chrono::duration<double>(now - d.last_sample_wall.front()).count(),
                      std::chrono::duration<double>(now - d.last_sample_wall.back()).count());
    }
  }
  bool open_published_log(const std::string& path) {
    published_log_.reset(std::fopen(path.c_str(), "a"));
    if (published_log_) std::fputs("# week tow_first_s sat code period_s n hex latency_first_ms latency_last_ms\n", published_log_.get());
    return published_log_ != nullptr;
  }

  // Publishes the periodic messages that are due; called often from the replay loop.
  void service(Clock::time_point now, const std::optional<gnss::GpsTime>& data_t) {
    if (now >= next_info_) {
      report(pubs_.info.write(info_));
      next_info_ = now + secs(cfg_.station_info_period_s);
    }
    if (now >= next_eph_) {
      for (const auto& e : ephemerides_) {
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
      if (const auto rt = realtime_ ? realtime_() : std::nullopt) {
        h.detail += "; " + realtime_detail(*rt);
        if (realtime_degraded(*rt, overruns_at_hb_)) h.health = proto::Health::kDegraded;
        overruns_at_hb_ = rt->overruns;
        sum_.realtime = rt;
      }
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

  // LNAV predictions of the subframe after the next edge, for the GPS satellites of epoch e: from
  // the copies this station observed (a receiver source), else — a satellite with no observed
  // copy yet, or a RINEX replay — encoded from the nav store.
  void predict_bits(const gnss::ObsEpoch& e) {
    if (!cfg_.lnav_predictions) return;
    const gnss::GpsTime edge = next_subframe_edge(e.time);
    if (last_edge_ && edge <= *last_edge_) return;
    last_edge_ = edge;
    for (const auto& s : e.sats) {
      if (s.sat.sys != gnss::System::Gps) continue;
      if (auto it = observed_.find(s.sat); it != observed_.end() && !it->second.empty()) {
        predict_observed(s.sat, it->second, edge);
        continue;
      }
      if (store_.size() == 0) continue;
      auto p = predict_lnav_subframe(store_, s.sat, edge);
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
      if (report(pubs_.bits.write(own(std::move(*p))))) {
        ++sum_.bitstreams_published;
        ++sum_.lnav_predictions_from_nav_store;
      }
    }
  }

  void predict_observed(const gnss::SatId& sat, const nav::codecs::LnavObservedCopies& copies, const gnss::GpsTime& edge) {
    auto p = copies.predict(edge);
    if (!p) {  // no copy of this subframe/page yet, or a stale one after an upload
      ++sum_.lnav_predictions_withheld;
      return;
    }
    nav::SymbolStreamFields f;
    f.sat = sat;
    f.sig = gnss::signals::kGpsL1CA;
    f.t_first = edge;
    f.symbol_period_ns = kLnavBitPeriodNs;
    f.symbols = std::move(p->bits);
    f.kind = nav::SymbolKind::kPredicted;
    f.validity = nav::GpsInterval{edge, edge + 6.0};
    auto st = nav::SymbolStream::make(std::move(f), "lnav_prediction:" + sat.to_string());
    if (!st) {
      ++sum_.lnav_prediction_errors;
      return;
    }
    if (report(pubs_.bits.write(own(std::move(*st))))) {
      ++sum_.bitstreams_published;
      ++sum_.lnav_predictions_observed;
    }
  }

  void publish_symbols() {
    for (auto& s : pending_symbols_)
      if (report(pubs_.bits.write(own(std::move(s))))) ++sum_.observed_streams_published;
    pending_symbols_.clear();
  }

  bool publish_epoch(gnss::ObsEpoch e) {
    predict_bits(e);
    publish_symbols();
    proto::ObservationMsg m;
    m.source_id = cfg_.id;
    m.kind = proto::SourceKind::kStation;
    m.seq = seq_++;
    last_signals_.clear();
    for (const auto& so : e.sats)
      for (const auto& g : so.signals)
        if (g.carrier_cyc) last_signals_.push_back(so.sat.to_string() + ":" + g.sig.code());
    m.epoch = std::move(e);
    for (auto& p : pushes_) p->on_epoch(m.epoch);
    // Drop signals beyond the wire bound rather than the whole epoch.
    m.publish_wall_ns = proto::wall_now_ns();
    if (report(pubs_.obs.write(m))) {
      ++sum_.epochs_published;
      return true;
    }
    return false;
  }

  const StationSummary& summary() const {
    sum_.sbas_latency_p50_s = latency_.quantile_s(0.5);
    sum_.sbas_latency_p99_s = latency_.quantile_s(0.99);
    sum_.sbas_latency_max_s = latency_.max_s();
    sum_.sbas_corrected_latency_p50_s = latency_corrected_.quantile_s(0.5);
    sum_.sbas_corrected_latency_p99_s = latency_corrected_.quantile_s(0.99);
    return sum_;
  }
  // The signals with a carrier phase in the last published epoch ("G05:1C").
  const std::vector<std::string>& last_signals() const { return last_signals_; }

 private:
  // A stream as this station's BitStream.
  proto::BitStreamMsg own(nav::SymbolStream s) const { return proto::BitStreamMsg{cfg_.id, std::move(s), {cfg_.id}, 1}; }
  static Clock::duration secs(double s) {
    return std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(s));
  }
  void log_published(const nav::SymbolStream& s, double lat_first_s, double lat_last_s) {
    std::string hex;
    for (size_t k = 0; k < s.size(); k += 4) {
      unsigned v = 0;
      for (size_t j = 0; j < 4; ++j) v = (v << 1) | (k + j < s.size() ? s.symbols()[k + j] : 0u);
      hex.push_back("0123456789ABCDEF"[v]);
    }
    const gnss::GpsTime t = s.t_first();
    fmt::print(published_log_.get(), "{} {:.3f} {} {} {:g} {} {} {:.3f} {:.3f}\n", t.week(), t.tow_s(), s.sat().to_string(),
               s.sig().code(), s.symbol_period_s(), s.size(), hex, lat_first_s * 1e3, lat_last_s * 1e3);
  }
  bool report(const gnss::Status& s) {
    if (s) return true;
    ++sum_.write_errors;
    if (sum_.write_errors <= 10) fmt::print(stderr, "ldrn_station[{}]: {}\n", cfg_.id, s.error().message());
    return false;
  }

  StationConfig cfg_;
  Publishers pubs_;
  proto::StationInfoMsg info_;
  std::vector<nav::Ephemeris> ephemerides_;  // as received, republished periodically
  nav::NavStore store_;
  std::vector<nav::SymbolStream> pending_symbols_;
  std::vector<std::string> last_signals_;
  std::optional<gnss::GpsTime> last_edge_;
  std::map<gnss::SatId, nav::codecs::LnavObservedCopies> observed_;  // LNAV subframes as received
  mutable StationSummary sum_;
  LatencyHistogram latency_;            // SBAS raw symbols: last sample to publication
  LatencyHistogram latency_corrected_;  // SBAS re-encoded messages' symbols
  std::unique_ptr<std::FILE, int (*)(std::FILE*)> published_log_{nullptr, &std::fclose};
  std::function<std::optional<source::RealtimeStatus>()> realtime_;
  std::vector<std::unique_ptr<RtcmPush>> pushes_;
  int64_t overruns_at_hb_ = 0;
  uint32_t seq_ = 0, hb_seq_ = 0;
  Clock::time_point next_info_{}, next_eph_{}, next_hb_{};
};

// StationInfo from the configuration, falling back to what the source knows.
gnss::Result<proto::StationInfoMsg> station_info(const StationConfig& cfg, const SourceMetadata& m,
                                                 const std::string& config_path) {
  proto::StationInfoMsg info;
  info.station_id = cfg.id;
  info.name = cfg.name.empty() ? m.marker_name.substr(0, proto::kMaxNameChars) : cfg.name;
  if (cfg.arp_ecef_m) {
    info.arp_ecef_m = {(*cfg.arp_ecef_m)[0], (*cfg.arp_ecef_m)[1], (*cfg.arp_ecef_m)[2]};
  } else if (cfg.arp_llh) {
    info.arp_ecef_m = gnss::ecef_from_geodetic(
        {(*cfg.arp_llh)[0] * gnss::kDegToRad, (*cfg.arp_llh)[1] * gnss::kDegToRad, (*cfg.arp_llh)[2]});
  } else if (m.approx_arp_ecef_m) {
    info.arp_ecef_m = *m.approx_arp_ecef_m;  // e.g. APPROX POSITION XYZ + ANTENNA: DELTA H/E/N
  } else {
    return gnss::Error{config_path,
                       fmt::format("no station.arp_ecef_m/arp_llh and no APPROX POSITION XYZ in {}", m.origin)};
  }
  info.antenna_type = (cfg.antenna_type.empty() ? m.antenna_type : cfg.antenna_type).substr(0, proto::kMaxIdChars);
  info.receiver_type = (cfg.receiver_type.empty() ? m.receiver_type : cfg.receiver_type).substr(0, proto::kMaxIdChars);
  info.signals = m.signals;
  if (info.signals.size() > proto::kMaxStationSignals) info.signals.resize(proto::kMaxStationSignals);  // the wire's bound
  return info;
}

gnss::Result<std::unique_ptr<RinexReplaySource>> open_rinex_source(const StationArgs& a, const StationConfig& cfg) {
  RinexReplayOptions o;
  o.rinex_path = a.rinex_path;
  o.nav_paths = a.nav_paths;
  o.speed = a.speed;
  o.start = a.start;
  o.sync_wall_s = a.sync_wall_s;
  o.loop = a.loop;
  const std::string symbols_path = a.symbols_path.empty() ? cfg.symbols_log : a.symbols_path;
  if (!symbols_path.empty()) o.symbols_path = symbols_path;
  o.symbol_options.signals = cfg.symbol_signals;
  o.symbol_options.error_model = cfg.symbol_errors_cn0 ? SymbolErrorModel::kCn0 : SymbolErrorModel::kNone;
  o.symbol_options.extra_error_rate = cfg.symbol_extra_error_rate;
  o.symbol_options.seed = cfg.symbol_seed;
  o.station_id = cfg.id;
  return RinexReplaySource::open(std::move(o));
}

// The station's antenna reference point from its configuration, if given there.
std::optional<gnss::Vec3> configured_arp(const StationConfig& cfg) {
  if (cfg.arp_ecef_m) return gnss::Vec3((*cfg.arp_ecef_m)[0], (*cfg.arp_ecef_m)[1], (*cfg.arp_ecef_m)[2]);
  if (cfg.arp_llh)
    return gnss::ecef_from_geodetic(
        {(*cfg.arp_llh)[0] * gnss::kDegToRad, (*cfg.arp_llh)[1] * gnss::kDegToRad, (*cfg.arp_llh)[2]});
  return std::nullopt;
}

gnss::Result<std::unique_ptr<ObservationSource>> open_receiver_source(const StationConfig& cfg) {
  ReceiverSourceOptions o;
  auto ro = sdr::receiver_options(cfg.receiver_config, {});
  if (!ro) return ro.error();
  o.receiver = *ro;
  o.receiver.position_ecef_m = configured_arp(cfg);
  o.realtime = cfg.source_realtime;
  o.marker_name = cfg.id;
  o.antenna_type = cfg.antenna_type;
  if (std::find(cfg.symbol_signals.begin(), cfg.symbol_signals.end(), gnss::signals::kSbasL1) != cfg.symbol_signals.end()) {
    SbasBatchOptions b;
    b.batch_symbols = cfg.symbol_batch_symbols;
    b.max_latency_s = cfg.symbol_max_latency_s;
    b.corrected = cfg.symbol_corrected;
    b.extra_error_rate = cfg.symbol_extra_error_rate;
    b.seed = cfg.symbol_seed;
    o.sbas = b;
  }
  source::ReceiverStreamsConfig sc;
  sc.kind = cfg.source_kind;
  sc.paths = cfg.source_paths;
  if (sc.kind == "pipe" && sc.paths.size() > 1) sc.paths.resize(1);  // the station's pipe: one band
  sc.host = cfg.source_host;
  sc.port = cfg.source_port;
  sc.datatype = cfg.source_datatype;
  sc.sample_rate_hz = cfg.source_sample_rate_hz;
  sc.center_frequency_hz = cfg.source_center_frequency_hz;
  sc.start_gpst = cfg.source_start_gpst;
  auto specs = source::stream_specs(sc);
  if (!specs) return specs.error();
  o.streams = std::move(*specs);
  auto src = ReceiverSource::open(std::move(o));
  if (!src) return src.error();
  return std::unique_ptr<ObservationSource>(std::move(*src));
}

// The receiver's epochs on the station's replay clock (frontend/paced_source.hpp): --start
// (GPST: earlier epochs are warm-up), --speed, --sync-wall or --sync-wall-file, --ready-file.
gnss::Result<PacingOptions> receiver_pacing(const StationArgs& a) {
  PacingOptions p;
  if (!a.start.empty()) {
    auto t = gnss::parse_gps_time(a.start);
    if (!t) return gnss::Error{"--start", "with a receiver source: a GPS time (\"WEEK:TOW\" or a GPST date), " + t.error().what};
    p.start = *t;
  }
  p.speed = a.speed;
  p.sync_wall_s = a.sync_wall_s;
  p.sync_wall_file = a.sync_wall_file;
  p.ready_file = a.ready_file;
  return p;
}

gnss::Result<std::unique_ptr<ObservationSource>> open_source(const StationArgs& a, const StationConfig& cfg,
                                                              const std::atomic<bool>& stop) {
  if (cfg.source_kind != "rinex") {
    auto pacing = receiver_pacing(a);
    if (!pacing) return pacing.error();
    auto rx = open_receiver_source(cfg);
    if (!rx) return rx.error();
    if (!pacing->active()) return rx;
    return std::unique_ptr<ObservationSource>(std::make_unique<PacedSource>(std::move(*rx), *pacing, &stop));
  }
  if (!a.sync_wall_file.empty() || !a.ready_file.empty())
    return gnss::Error{a.config_path, "--sync-wall-file and --ready-file are for a receiver source (source.kind)"};
  if (a.rinex_path.empty()) return gnss::Error{a.config_path, "source.kind = \"rinex\" needs --rinex FILE"};
  auto src = open_rinex_source(a, cfg);
  if (!src) return src.error();
  return std::unique_ptr<ObservationSource>(std::move(*src));
}

// Participant and writers; waits for the configured number of observation readers. The exit
// code on failure (2 setup, 3 not enough subscribers), 0 when ready.
int connect(const StationConfig& cfg, std::optional<proto::Participant>* part, std::optional<Publishers>* pubs) {
  auto p = proto::Participant::create(cfg.domain_id);
  if (!p) {
    fmt::print(stderr, "error: {}\n", p.error().message());
    return 2;
  }
  part->emplace(std::move(*p));
  auto w = make_publishers(**part, cfg);
  if (!w) {
    fmt::print(stderr, "error: {}\n", w.error().message());
    return 2;
  }
  pubs->emplace(std::move(*w));
  if (cfg.wait_subscribers > 0) {
    const int m = (*pubs)->obs.wait_matched(cfg.wait_subscribers,
                                            std::chrono::milliseconds(static_cast<int64_t>(cfg.wait_timeout_s * 1000)));
    if (m < cfg.wait_subscribers) {
      fmt::print(stderr, "error: ldrn_station[{}]: {} of {} subscribers matched after {} s\n", cfg.id, m,
                 cfg.wait_subscribers, cfg.wait_timeout_s);
      return 3;
    }
  }
  return 0;
}

// Epochs from the source to the node until the stream ends, max_epochs have been published or
// stop becomes true. 0, or 2 on a source error.
int run_loop(ObservationSource& src, Node& node, const std::atomic<bool>& stop, std::optional<size_t> max_epochs) {
  std::optional<gnss::GpsTime> published_t;
  for (;;) {
    auto item = src.next();
    if (!item) {
      fmt::print(stderr, "error: {}\n", item.error().message());
      return 2;
    }
    if (!*item) return 0;
    SourceEpoch& se = **item;
    if (auto u = src.take_navigation(); !u.empty()) node.on_navigation(u);
    if (!node.wait_until(se.due_wall, stop, published_t)) return 0;
    node.on_symbols(src.take_symbols(se.epoch));
    const gnss::GpsTime t = se.epoch.time;
    if (node.publish_epoch(std::move(se.epoch))) {
      published_t = t;
      src.epoch_published(t);
    }
    if (max_epochs && node.summary().epochs_published >= *max_epochs) return 0;
  }
}

void print_summary(const std::string& id, const StationSummary& s, const ObservationSource& src,
                   const std::vector<std::string>& last_signals) {
  fmt::print(stderr,
             "ldrn_station[{}]: {} epochs, {} ephemeris messages ({} ephemerides received from the source), {} LNAV bit "
             "predictions published ({} from observed "
             "subframes, {} from the nav store; {} withheld: no or stale copy; {} not encodable; {} content changes seen), "
             "{} write errors\n",
             id, s.epochs_published, s.ephemerides_published, s.ephemerides_received, s.bitstreams_published, s.lnav_predictions_observed,
             s.lnav_predictions_from_nav_store, s.lnav_predictions_withheld, s.lnav_prediction_errors,
             s.lnav_content_changes, s.write_errors);
  if (s.sbas_streams_published)
    fmt::print(stderr,
               "ldrn_station[{}]: SBAS symbols published as demodulated: {} streams, {} symbols; latency from a symbol's "
               "last sample to its publication p50 {:.1f} ms, p99 {:.1f} ms, max {:.1f} ms\n",
               id, s.sbas_streams_published, s.sbas_symbols_published, s.sbas_latency_p50_s.value_or(0) * 1e3,
               s.sbas_latency_p99_s.value_or(0) * 1e3, s.sbas_latency_max_s.value_or(0) * 1e3);
  if (s.sbas_corrected_latency_p50_s)
    fmt::print(stderr, "ldrn_station[{}]: SBAS corrected (re-encoded) symbols: latency p50 {:.1f} ms, p99 {:.1f} ms\n", id,
               *s.sbas_corrected_latency_p50_s * 1e3, s.sbas_corrected_latency_p99_s.value_or(0) * 1e3);
  for (const auto& l : src.summary_lines(s.observed_streams_published)) fmt::print(stderr, "ldrn_station[{}]: {}\n", id, l);
  fmt::print(stderr, "ldrn_station[{}]: signals in its last epoch: {} ({})\n", id, last_signals.size(),
             fmt::join(last_signals, " "));
}

}  // namespace

int run_station(const StationArgs& a, const std::atomic<bool>& stop, StationSummary* summary_out) {
  auto cfg = load_station_config(a.config_path);
  if (!cfg) {
    fmt::print(stderr, "error: {}\n", cfg.error().message());
    return 2;
  }
  if (a.domain_id) cfg->domain_id = *a.domain_id;
  auto src = open_source(a, *cfg, stop);
  if (!src) {
    fmt::print(stderr, "error: {}\n", src.error().message());
    return 2;
  }
  auto info = station_info(*cfg, (*src)->metadata(), a.config_path);
  if (!info) {
    fmt::print(stderr, "error: {}\n", info.error().message());
    return 2;
  }
  std::optional<proto::Participant> part;
  std::optional<Publishers> pubs;
  if (const int rc = connect(*cfg, &part, &pubs)) return rc;
  Node node(*cfg, std::move(*pubs), std::move(*info));
  if (!cfg->symbols_published_log.empty() && !node.open_published_log(cfg->symbols_published_log)) {
    fmt::print(stderr, "error: {}: symbols.published_log: cannot open for appending\n", cfg->symbols_published_log);
    return 2;
  }
  for (const auto& pc : cfg->ntrip_push) {
    auto o = rtcm_push_options(pc);
    if (!a.quiet) o.caster.log = [id = cfg->id](const std::string& m) { fmt::print(stderr, "ldrn_station[{}]: {}\n", id, m); };
    auto p = std::make_unique<RtcmPush>(std::move(o));
    if (auto st = p->start(); !st) {
      fmt::print(stderr, "error: {}: ntrip_push: {}\n", a.config_path, st.error().message());
      return 2;
    }
    node.add_push(std::move(p));
  }
  (*src)->set_symbol_sink([&node](std::vector<DueSymbols> d) { node.on_due_symbols(std::move(d)); });
  node.set_realtime([&s = **src] { return s.realtime_status(); });
  if (!a.quiet) fmt::print(stderr, "ldrn_station[{}]: {} (domain {})\n", cfg->id, (*src)->describe(), cfg->domain_id);
  const int rc = run_loop(**src, node, stop, a.max_epochs);
  // Let reliable readers acknowledge the last samples before the participant goes away.
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  for (const auto& p : node.pushes()) {
    p->stop();  // sends what is queued (bounded), then closes
    if (a.quiet) continue;
    const auto& ps = p->push_stats();
    const auto& r = p->options().caster.request;
    fmt::print(stderr,
               "ldrn_station[{}]: ntrip push {}:{}/{} (v{}): {} epochs encoded, {} bytes sent, {} dropped, {} connections, {} refused, "
               "{} failures{}\n",
               cfg->id, r.host, r.port, r.mountpoint, ntrip::to_string(r.version), p->stream_stats().epochs_sent, ps.bytes_sent.load(),
               ps.bytes_dropped.load(), ps.connects.load(), ps.refusals.load(), ps.failures.load(),
               p->last_error().empty() ? "" : "; last error: " + p->last_error());
  }
  if (!a.quiet) print_summary(cfg->id, node.summary(), **src, node.last_signals());
  if (summary_out) {
    *summary_out = node.summary();
    summary_out->realtime = (*src)->realtime_status();
  }
  return rc;
}

}  // namespace ldrn::station

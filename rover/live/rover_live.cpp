#include "rover/live/rover_live.hpp"

#include <chrono>
#include <cstdio>
#include <deque>
#include <fmt/format.h>
#include <map>
#include <memory>
#include <thread>

#include "common/nav/rinex_nav.hpp"
#include "common/rinex/obs.hpp"
#include "common/solution/nmea.hpp"
#include "common/solution/pos_file.hpp"
#include "proto/dds.hpp"
#include "common/gnss/replay_clock.hpp"
#include "rover/assist/nav_bits.hpp"
#include "rover/config/antennas.hpp"
#include "rover/config/aperture_config.hpp"
#include "rover/live/live_config.hpp"
#include "rover/rtk/engine.hpp"

namespace ldrn::rover {

namespace {

using namespace proto;
using gnss::ReplayClock;
using gnss::wall_from_unix_s;
using Clock = std::chrono::system_clock;
constexpr int64_t kS = 1'000'000'000;

solution::Quality quality_of(rtk::FixStatus s) {
  switch (s) {
    case rtk::FixStatus::kFixed: return solution::Quality::kFix;
    case rtk::FixStatus::kFloat: return solution::Quality::kFloat;
    default: return solution::Quality::kSingle;
  }
}
FixKind fix_of(rtk::FixStatus s) {
  switch (s) {
    case rtk::FixStatus::kFixed: return FixKind::kFixed;
    case rtk::FixStatus::kFloat: return FixKind::kFloat;
    case rtk::FixStatus::kSingle: return FixKind::kSingle;
    default: return FixKind::kNone;
  }
}

struct Endpoints {
  MsgReader<StationInfoMsg> info;
  MsgReader<ObservationMsg> obs;
  MsgReader<EphemerisMsg> eph;
  MsgReader<StationAssignmentMsg> assign;
  MsgReader<HeartbeatMsg> hb_in;
  MsgReader<BitStreamMsg> bits;
  MsgWriter<SolutionMsg> sol;
  MsgWriter<StationRequestMsg> req;
  MsgWriter<HeartbeatMsg> hb;
};

gnss::Result<Endpoints> make_endpoints(const Participant& p) {
  auto info = MsgReader<StationInfoMsg>::create(p, topics::kAssistStationInfo, QosProfile::kState);
  if (!info) return info.error();
  auto obs = MsgReader<ObservationMsg>::create(p, topics::kAssistObservation, QosProfile::kAssist);
  if (!obs) return obs.error();
  auto eph = MsgReader<EphemerisMsg>::create(p, topics::kAssistEphemeris, QosProfile::kState);
  if (!eph) return eph.error();
  auto assign = MsgReader<StationAssignmentMsg>::create(p, topics::kStationAssignment, QosProfile::kState);
  if (!assign) return assign.error();
  auto hb_in = MsgReader<HeartbeatMsg>::create(p, topics::kHeartbeat, QosProfile::kHeartbeat);
  if (!hb_in) return hb_in.error();
  auto bits = MsgReader<BitStreamMsg>::create(p, topics::kAssistBitStream, QosProfile::kAssist);
  if (!bits) return bits.error();
  auto sol = MsgWriter<SolutionMsg>::create(p, topics::kSolution, QosProfile::kEvent);
  if (!sol) return sol.error();
  auto req = MsgWriter<StationRequestMsg>::create(p, topics::kStationRequest, QosProfile::kEvent);
  if (!req) return req.error();
  auto hb = MsgWriter<HeartbeatMsg>::create(p, topics::kHeartbeat, QosProfile::kHeartbeat);
  if (!hb) return hb.error();
  return Endpoints{std::move(*info), std::move(*obs), std::move(*eph), std::move(*assign),
                   std::move(*hb_in), std::move(*bits), std::move(*sol), std::move(*req), std::move(*hb)};
}

struct StationFeed {
  std::optional<StationInfoMsg> info;
  std::deque<ObservationMsg> epochs;  // time order, bounded
  int64_t last_recv_wall_ns = 0;
};

// A heartbeat must put the network this much further ahead (data time) to realign the replay.
constexpr double kRealignMinS = 1e-3;

class Live {
 public:
  Live(const RoverLiveArgs& a, LiveOptions o, Endpoints ep, nav::NavStore& nav, gnss::Vec3 approx)
      : a_(a), o_(std::move(o)), ep_(std::move(ep)), nav_(nav), approx_(approx) {}

  void poll(int64_t now) {
    ep_.info.take([&](Decoded<StationInfoMsg>&& d) {
      if (d.ok()) feeds_[d.value->station_id].info = *d.value;
    });
    ep_.eph.take([&](Decoded<EphemerisMsg>&& d) {
      if (d.ok()) nav_.add(d.value->eph);
    });
    ep_.obs.take(
        [&](Decoded<ObservationMsg>&& d) {
          if (!d.ok()) return;
          auto& f = feeds_[d.value->source_id];
          f.last_recv_wall_ns = now;
          if (!first_assist_) first_assist_ = std::make_pair(d.value->epoch.time, now);
          if (f.epochs.empty() || d.value->epoch.time > f.epochs.back().epoch.time) f.epochs.push_back(std::move(*d.value));
          while (f.epochs.size() > 64) f.epochs.pop_front();
        },
        4096);
    ep_.bits.take([&](Decoded<BitStreamMsg>&& d) {
      if (d.ok()) on_bits(std::move(*d.value));
    });
    ep_.hb_in.take([&](Decoded<HeartbeatMsg>&& d) {
      // The server's heartbeat carries the network time (undelayed by any added age of data).
      // A station that was late when a heartbeat went out makes that network time late, never
      // early: keep the pair that puts the network furthest ahead (it only moves forward).
      if (!d.ok() || d.value->kind != SourceKind::kServer || !d.value->last_data_time) return;
      const auto p = std::make_pair(*d.value->last_data_time, d.value->wall_ns);
      if (!network_time_) {
        network_time_ = p;
        return;
      }
      const double ahead_s =
          (p.first - network_time_->first) - static_cast<double>(p.second - network_time_->second) * 1e-9 * a_.speed;
      if (ahead_s > kRealignMinS) {
        network_time_ = p;
        ++network_time_updates_;
      }
    });
    ep_.assign.take([&](Decoded<StationAssignmentMsg>&& d) {
      if (d.ok() && d.value->rover_id == o_.rover_id) on_assignment(*d.value);
    });
    if (now >= next_request_) {
      request();
      // Until a station is assigned, ask often (100 ms); then at the configured period.
      const double period_s = station_.empty() ? std::min(0.1, o_.request_period_s) : o_.request_period_s;
      next_request_ = now + static_cast<int64_t>(period_s * 1e9);
    }
    if (now >= next_hb_) {
      HeartbeatMsg h;
      h.node_id = o_.rover_id;
      h.kind = SourceKind::kRover;
      h.seq = hb_seq_++;
      h.wall_ns = now;
      h.published = sum_.epochs;
      h.detail = station_.empty() ? "no station" : "station " + station_;
      (void)ep_.hb.write(h);
      next_hb_ = now + kS;
    }
    check_silence(now);
  }

  // Polls DDS until wall time `until` (or stop); returns false when stopped.
  bool wait_until(Clock::time_point until, const std::atomic<bool>& stop) {
    for (;;) {
      if (stop.load()) return false;
      poll(wall_now_ns());
      const auto now = Clock::now();
      if (now >= until) return true;
      std::this_thread::sleep_for(std::min<Clock::duration>(until - now, std::chrono::milliseconds(2)));
    }
  }

  const std::optional<std::pair<gnss::GpsTime, int64_t>>& first_assist() const { return first_assist_; }
  // (network data time, wall ns) from the server's heartbeats: the one furthest ahead so far;
  // network_time_updates() counts how often a later heartbeat moved it forward.
  const std::optional<std::pair<gnss::GpsTime, int64_t>>& network_time() const { return network_time_; }
  uint64_t network_time_updates() const { return network_time_updates_; }

  // The base epoch for rover time t: newest of the current station with time <= t (1 ms).
  const ObservationMsg* base_for(const gnss::GpsTime& t) const {
    auto it = feeds_.find(station_);
    if (it == feeds_.end()) return nullptr;
    const ObservationMsg* best = nullptr;
    for (const auto& e : it->second.epochs)
      if (e.epoch.time - t <= 1e-3) best = &e;
    return best;
  }
  bool have_epoch_at(const gnss::GpsTime& t) const {
    const auto* b = base_for(t);
    return b && std::abs(b->epoch.time - t) <= 1e-3;
  }

  gnss::Status process(const gnss::ObsEpoch& re, std::FILE* age_csv, solution::PosWriter& pw, std::FILE* nmea) {
    std::string note = std::exchange(note_, "");
    const ObservationMsg* b = base_for(re.time);
    if (b && re.time - b->epoch.time > std::min(o_.rtk.max_age_s, o_.max_base_age_s)) b = nullptr;  // never stale
    if (b && (!engine_ || engine_station_ != station_)) {
      if (auto s = make_engine(); !s) return s;
    }
    rtk::EpochSolution s;
    if (engine_ && b) {
      s = engine_->process(re, &b->epoch);
    } else {
      ++sum_.without_assistance;
      if (!warned_no_assist_) {
        fmt::print(stderr, "ldrn_rover[{}]: no assistance{} at {}: no RTK solution until it arrives\n", o_.rover_id,
                   station_.empty() ? " (no station assigned)" : " from " + station_, re.time.to_string());
        warned_no_assist_ = true;
      }
      s.time = re.time;
      s.status = rtk::FixStatus::kNone;
      if (engine_) s = engine_->process(re, nullptr);
      if (s.status == rtk::FixStatus::kFixed || s.status == rtk::FixStatus::kFloat) s.status = rtk::FixStatus::kNone;
    }
    if (b) warned_no_assist_ = false;
    ++sum_.epochs;
    switch (s.status) {
      case rtk::FixStatus::kFixed: ++sum_.fixed; break;
      case rtk::FixStatus::kFloat: ++sum_.floats; break;
      case rtk::FixStatus::kSingle: ++sum_.single; break;
      case rtk::FixStatus::kNone: ++sum_.none; break;
    }
    const bool has_age = b != nullptr;
    const double age_s = has_age ? re.time - b->epoch.time : 0.0;
    if (has_age) {
      age_sum_ += age_s;
      ++age_n_;
    }
    fmt::print(age_csv, "{},{:.3f},{},{},{},{},{}\n", re.time.week(), re.time.tow_s(), has_age ? station_ : "",
               has_age ? fmt::format("{:.3f}", age_s) : "", rtk::to_string(s.status), s.diag.n_dd, note);
    if (s.status != rtk::FixStatus::kNone) {
      solution::PosRecord rec;
      rec.t = s.time;
      rec.r_ecef_m = s.r_ecef_m;
      rec.q = quality_of(s.status);
      rec.ns = s.n_sats;
      if (s.status != rtk::FixStatus::kSingle) rec.cov_ecef_m2 = s.cov_r_m2;
      rec.age_s = age_s;
      rec.ratio = s.status == rtk::FixStatus::kFixed ? std::min(s.ratio, 999.9) : 0.0;
      if (auto st = pw.write(rec); !st) return st;
      fmt::print(nmea, "{}\r\n", solution::nmea_gga(rec, s.n_sats, 1.0));
      SolutionMsg m;
      m.rover_id = o_.rover_id;
      m.time = s.time;
      m.r_ecef_m = s.r_ecef_m;
      m.v_ecef_mps = s.v_ecef_mps;
      m.cov_r_m2 = 0.5 * (s.cov_r_m2 + s.cov_r_m2.transpose());
      m.fix = fix_of(s.status);
      m.n_dd = s.diag.n_dd;
      m.n_sats = s.n_sats;
      m.test_statistic = std::isfinite(s.diag.nis_per_dof) ? s.diag.nis_per_dof : 0.0;
      m.ratio = std::isfinite(s.ratio) ? std::min(s.ratio, 1e6) : 0.0;
      m.age_of_data_s = age_s;
      m.reference_station = b ? station_ : "";
      if (auto st = ep_.sol.write(m); !st && ++sol_errors_ <= 5)
        fmt::print(stderr, "ldrn_rover[{}]: {}\n", o_.rover_id, st.error().message());
    }
    return {};
  }

  RoverLiveSummary summary() const {
    auto s = sum_;
    s.mean_age_s = age_n_ ? age_sum_ / static_cast<double>(age_n_) : 0.0;
    return s;
  }
  const std::string& station() const { return station_; }
  void set_bits_log(std::FILE* f) { bits_log_ = f; }

 private:
  // Fused navigation symbols from the server: kept for the receiver, logged.
  void on_bits(BitStreamMsg m) {
    ++sum_.bit_streams;
    if (m.sig.sys == gnss::System::Sbas) ++sum_.sbas_bit_streams;
    if (bits_log_) {
      if (auto lines = symbol_log_lines(m))
        for (const auto& l : *lines) std::fprintf(bits_log_, "%s\n", nav::codecs::format_symbol_log_line(l).c_str());
    }
    const gnss::GpsTime t = m.t_first;
    nav_bits_.add(std::move(m));
    if (sum_.bit_streams % 256 == 0) nav_bits_.prune(t);
  }

  void request() {
    StationRequestMsg q;
    q.rover_id = o_.rover_id;
    q.seq = req_seq_++;
    if (a_.station) {
      q.mode = RequestMode::kStation;
      q.station_id = *a_.station;
    } else {
      q.mode = RequestMode::kNearest;
      q.r_ecef_m = approx_;
    }
    (void)ep_.req.write(q);
  }

  void on_assignment(const StationAssignmentMsg& a) {
    candidates_ = a.candidates;
    if (station_.empty() && !candidates_.empty()) {
      station_ = candidates_.front().station_id;
      if (!a_.quiet)
        fmt::print(stderr, "ldrn_rover[{}]: using station {} ({:.1f} m away)\n", o_.rover_id, station_,
                   candidates_.front().distance_m);
    }
  }

  bool alive(const std::string& id, int64_t now) const {
    auto it = feeds_.find(id);
    return it != feeds_.end() && it->second.last_recv_wall_ns > 0 &&
           now - it->second.last_recv_wall_ns <= static_cast<int64_t>(o_.station_silent_s * 1e9);
  }

  void check_silence(int64_t now) {
    if (station_.empty()) return;
    auto it = feeds_.find(station_);
    const int64_t last = it == feeds_.end() ? 0 : it->second.last_recv_wall_ns;
    if (last == 0 || alive(station_, now)) return;
    for (const auto& c : candidates_) {
      if (c.station_id == station_ || !alive(c.station_id, now)) continue;
      const double silent_s = static_cast<double>(now - last) * 1e-9;
      fmt::print(stderr, "ldrn_rover[{}]: station {} silent for {:.2f} s: switching to {} ({:.1f} m away)\n",
                 o_.rover_id, station_, silent_s, c.station_id, c.distance_m);
      note_ = fmt::format("switch {}->{} after {:.2f}s", station_, c.station_id, silent_s);
      station_ = c.station_id;
      ++sum_.switches;
      request();
      return;
    }
  }

  gnss::Status make_engine() {
    auto it = feeds_.find(station_);
    if (it == feeds_.end() || !it->second.info) return {};  // no position yet: wait for StationInfo
    const auto& info = *it->second.info;
    auto ant = load_antenna_models(o_.rtk, info.antenna_type);
    if (!ant) return ant.error();
    auto table = load_difference_table(o_.rtk);
    if (!table) return table.error();
    engine_ = std::make_unique<rtk::RtkEngine>(o_.rtk, nav_, info.arp_ecef_m, ant->models, std::move(*table));
    engine_station_ = station_;
    return {};
  }

  const RoverLiveArgs& a_;
  LiveOptions o_;
  Endpoints ep_;
  nav::NavStore& nav_;
  gnss::Vec3 approx_;
  std::map<std::string, StationFeed> feeds_;
  std::vector<StationCandidateMsg> candidates_;
  std::string station_, engine_station_, note_;
  std::unique_ptr<rtk::RtkEngine> engine_;
  std::optional<std::pair<gnss::GpsTime, int64_t>> first_assist_, network_time_;
  RoverLiveSummary sum_;
  NavBitStore nav_bits_;
  std::FILE* bits_log_ = nullptr;
  double age_sum_ = 0;
  size_t age_n_ = 0, sol_errors_ = 0;
  bool warned_no_assist_ = false;
  uint32_t req_seq_ = 0, hb_seq_ = 0;
  uint64_t network_time_updates_ = 0;
  int64_t next_request_ = 0, next_hb_ = 0;
};

}  // namespace

int run_rover_live(const RoverLiveArgs& a) {
  static const std::atomic<bool> never{false};
  return run_rover_live(a, never, nullptr);
}

int run_rover_live(const RoverLiveArgs& a, const std::atomic<bool>& stop, RoverLiveSummary* summary_out) {
  auto o = load_live_options(a.config_path, a.sets);
  if (!o) {
    fmt::print(stderr, "error: {}\n", o.error().message());
    return 2;
  }
  if (a.domain_id) o->domain_id = *a.domain_id;
  if (!(a.speed > 0) || a.speed > 1000) {
    fmt::print(stderr, "error: --speed must be in (0, 1000]\n");
    return 2;
  }
  nav::NavStore nav;
  for (const auto& p : a.nav_paths) {
    auto nf = nav::read_nav(p);
    if (!nf) {
      fmt::print(stderr, "error: {}\n", nf.error().message());
      return 2;
    }
    nav::load_into(nav, *nf);
  }
  auto reader = rinex::ObsReader::open(a.rinex_path);
  if (!reader) {
    fmt::print(stderr, "error: {}\n", reader.error().message());
    return 2;
  }
  gnss::Vec3 approx{0, 0, 0};
  if (o->approx_ecef_m) approx = {(*o->approx_ecef_m)[0], (*o->approx_ecef_m)[1], (*o->approx_ecef_m)[2]};
  else if (reader->header().approx_position_ecef_m && reader->header().approx_position_ecef_m->norm() > 6e6)
    approx = *reader->header().approx_position_ecef_m;
  else if (!a.station) {
    fmt::print(stderr, "error: --nearest needs [live] approx_ecef_m or APPROX POSITION XYZ in {}\n", a.rinex_path);
    return 2;
  }
  auto part = Participant::create(o->domain_id);
  if (!part) {
    fmt::print(stderr, "error: {}\n", part.error().message());
    return 2;
  }
  auto ep = make_endpoints(*part);
  if (!ep) {
    fmt::print(stderr, "error: {}\n", ep.error().message());
    return 2;
  }
  auto pw = solution::PosWriter::open(a.out_pos);
  if (!pw) {
    fmt::print(stderr, "error: {}\n", pw.error().message());
    return 2;
  }
  const std::string nmea_path = a.out_nmea.empty() ? a.out_pos + ".nmea" : a.out_nmea;
  const std::string age_path = a.out_age_csv.empty() ? a.out_pos + ".age.csv" : a.out_age_csv;
  std::FILE* nmea = std::fopen(nmea_path.c_str(), "w");
  std::FILE* age = std::fopen(age_path.c_str(), "w");
  if (!nmea || !age) {
    fmt::print(stderr, "error: cannot write {} / {}\n", nmea_path, age_path);
    if (nmea) std::fclose(nmea);
    if (age) std::fclose(age);
    return 2;
  }
  std::fputs("gps_week,gps_tow_s,station,age_s,status,n_dd,note\n", age);
  const std::string bits_path = a.out_bits_log.empty() ? a.out_pos + ".navbits.txt" : a.out_bits_log;
  std::FILE* bits_log = std::fopen(bits_path.c_str(), "w");
  if (!bits_log) {
    fmt::print(stderr, "error: cannot write {}\n", bits_path);
    std::fclose(nmea);
    std::fclose(age);
    return 2;
  }
  const std::unique_ptr<std::FILE, int (*)(std::FILE*)> bits_guard(bits_log, &std::fclose);
  std::fputs("# ldrn nav symbols received by the rover (server's fused streams): gps_week tow_s sat sig "
             "symbol_period_s hex\n", bits_log);
  solution::PosHeaderInfo hi;
  hi.input_files = {a.rinex_path};
  for (const auto& n : a.nav_paths) hi.input_files.push_back(n);
  hi.options = {{"pos mode", "Kinematic (live, DDS assistance)"},
                {"station", a.station ? *a.station : "nearest"},
                {"rover id", o->rover_id}};
  pw->write_header(hi);

  Live live(a, *o, std::move(*ep), nav, approx);
  live.set_bits_log(bits_log);
  std::optional<gnss::ObsEpoch> re = reader->next();
  if (!re) {
    fmt::print(stderr, "error: {}: no observation epochs\n", a.rinex_path);
    return 2;
  }
  // Clock alignment.
  std::optional<ReplayClock> clock;
  if (a.sync_wall_s) {
    clock = ReplayClock{re->time, wall_from_unix_s(*a.sync_wall_s), a.speed};
  } else {
    const auto deadline = Clock::now() + std::chrono::milliseconds(static_cast<int64_t>(o->start_timeout_s * 1000));
    // Align to the network time of the server's heartbeat; the first assistance epoch is the
    // fallback (it lags the network by the added age of data).
    while (!live.network_time() && Clock::now() < deadline && !stop.load())
      live.wait_until(Clock::now() + std::chrono::milliseconds(20), stop);
    const auto& f = live.network_time() ? live.network_time() : live.first_assist();
    if (f) {
      const auto wall = Clock::time_point(std::chrono::nanoseconds(f->second));
      clock = ReplayClock{f->first, std::chrono::time_point_cast<Clock::duration>(wall), a.speed};
      while (re && re->time < f->first - 1e-3) re = reader->next();
      if (!a.quiet) fmt::print(stderr, "ldrn_rover[{}]: aligned to the network at {}\n", o->rover_id, f->first.to_string());
    } else {
      fmt::print(stderr, "ldrn_rover[{}]: no assistance received within {} s: running without (no RTK solutions)\n",
                 o->rover_id, o->start_timeout_s);
      clock = ReplayClock{re->time, Clock::now(), a.speed};
    }
  }
  // base_wait_ms is data time: at N x speed the rover waits base_wait_ms / N of wall time.
  const auto base_wait = std::chrono::microseconds(std::max<int64_t>(
      1000, static_cast<int64_t>(o->base_wait_ms * 1000.0 / a.speed)));
  int rc = 0;
  uint64_t realigned = live.network_time_updates();
  while (re && !stop.load()) {
    // Without --sync-wall the replay follows the network time: when a heartbeat shows the network
    // further ahead than the clock was aligned to (it was aligned to a late station), move on.
    if (!a.sync_wall_s && live.network_time() && live.network_time_updates() != realigned) {
      realigned = live.network_time_updates();
      const auto& f = *live.network_time();
      const auto wall = Clock::time_point(std::chrono::nanoseconds(f.second));
      const ReplayClock c{f.first, std::chrono::time_point_cast<Clock::duration>(wall), a.speed};
      if (c.wall_at(re->time) < clock->wall_at(re->time)) clock = c;
    }
    if (!live.wait_until(clock->wall_at(re->time), stop)) break;
    // Give the base epoch of this time a moment to arrive.
    const auto limit = Clock::now() + base_wait;
    while (!live.have_epoch_at(re->time) && Clock::now() < limit && !stop.load())
      live.wait_until(Clock::now() + std::chrono::milliseconds(1), stop);
    if (auto st = live.process(*re, age, *pw, nmea); !st) {
      fmt::print(stderr, "error: {}\n", st.error().message());
      rc = 2;
      break;
    }
    re = reader->next();
  }
  pw->flush();
  std::fclose(nmea);
  std::fclose(age);
  const auto s = live.summary();
  if (!a.quiet)
    fmt::print(stderr,
               "ldrn_rover[{}]: {} epochs: {} fixed, {} float, {} single, {} none; {} without assistance, {} station "
               "switches, mean age of data {:.3f} s; {} navigation bit streams ({} SBAS) -> {}, {}, {}, {}\n",
               o->rover_id, s.epochs, s.fixed, s.floats, s.single, s.none, s.without_assistance, s.switches,
               s.mean_age_s, s.bit_streams, s.sbas_bit_streams, a.out_pos, nmea_path, age_path, bits_path);
  if (summary_out) *summary_out = s;
  std::this_thread::sleep_for(std::chrono::milliseconds(200));  // let the last Solution go out
  return rc;
}

}  // namespace ldrn::rover
